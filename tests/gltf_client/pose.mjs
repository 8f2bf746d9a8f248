// three.js's GLTFLoader under node: loads a glTF/GLB and prints, for one animation played by three's
// AnimationMixer, the local pose of every node the animation moves at the given times (tests/cli_gltf_test.cpp
// compares them with animz's runtime).
//   ANIMZ_NODE_MODULES=DIR node pose.mjs FILE ANIMATION T...
// DIR holds the npm packages (scripts/setup.sh installs three there). Prints one line of JSON:
//   {"animations": [names], "images": [{index, width, height}], "names": {node: name},
//    "poses": [{"t", "nodes": {node: [qx, qy, qz, qw, tx, ty, tz, sx, sy, sz]},
//               "weights": {node: [morph target influences]} (the nodes the animation's weights channels move)}]}
// Exits 1 with a message on stderr when the file does not load.
import { readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

// A .gltf's data-URI buffers load through three's FileLoader, which reports progress with the browser's
// ProgressEvent; node has none.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};

// Buffers beside a source .gltf (not the data URIs animz writes) load from file: URLs, which node's fetch does not
// read: they are read here.
const nodeFetch = globalThis.fetch;
globalThis.fetch = async (input, init) => {
  const url = typeof input === 'string' ? input : input.url;
  if (!url.startsWith('file:')) return nodeFetch(input, init);
  return new Response(readFileSync(fileURLToPath(url)));
};

const modules = process.env.ANIMZ_NODE_MODULES;
const THREE = await import(pathToFileURL(join(modules, 'three/build/three.module.js')));
const { GLTFLoader } = await import(pathToFileURL(join(modules, 'three/examples/jsm/loaders/GLTFLoader.js')));

const [file, animationName, ...timeArgs] = process.argv.slice(2);
const fail = (message) => {
  console.error(`pose.mjs: ${file}: ${message}`);
  process.exit(1);
};

// Node has no image decoder (three.js uses the browser's): this plugin hands GLTFLoader a texture whose image
// is the size read from the embedded PNG or JPEG, after checking that the image's bytes are in the file.
const images = [];
class EmbeddedImages {
  constructor(parser) {
    this.parser = parser;
    this.name = 'animz_embedded_images';
  }
  async loadTexture(textureIndex) {
    const json = this.parser.json;
    const source = json.textures[textureIndex].source;
    const image = json.images[source];
    if (image.bufferView === undefined) throw new Error(`image ${source} is not embedded (uri ${image.uri})`);
    const bytes = new Uint8Array(await this.parser.getDependency('bufferView', image.bufferView));
    const size = imageSize(bytes, image.mimeType);
    if (!size) throw new Error(`image ${source} (${image.mimeType}) is not a PNG or JPEG`);
    images.push({ index: source, ...size });
    const texture = new THREE.Texture(size);
    texture.flipY = false;
    return texture;
  }
}

function imageSize(b, mime) {
  const view = new DataView(b.buffer, b.byteOffset, b.byteLength);
  if (mime === 'image/png' && b.length >= 24 && b[0] === 0x89 && b[1] === 0x50)
    return { width: view.getUint32(16), height: view.getUint32(20) };
  if (mime === 'image/jpeg' && b.length >= 4 && b[0] === 0xff && b[1] === 0xd8) {
    for (let i = 2; i + 9 < b.length;) {
      if (b[i] !== 0xff) return null;
      const marker = b[i + 1];
      if (marker >= 0xc0 && marker <= 0xc3) return { width: view.getUint16(i + 7), height: view.getUint16(i + 5) };
      i += 2 + view.getUint16(i + 2);
    }
  }
  return null;
}

let data;
try {
  data = readFileSync(file);
} catch (e) {
  fail(e.message);
}
const loader = new GLTFLoader();
loader.register((parser) => new EmbeddedImages(parser));
loader.parse(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), pathToFileURL(dirname(file)).href + '/', (gltf) => {
  const clip = gltf.animations.find((a) => a.name === animationName);
  if (!clip) fail(`no animation '${animationName}' (has ${gltf.animations.map((a) => a.name).join(', ')})`);
  // Node index -> three.js object, through the loader's own bookkeeping.
  const nodes = new Map();
  gltf.scene.traverse((o) => {
    const a = gltf.parser.associations.get(o);
    if (a && a.nodes !== undefined && !nodes.has(a.nodes)) nodes.set(a.nodes, o);
  });
  const json = gltf.parser.json;
  const channels = json.animations.find((a) => a.name === animationName).channels;
  const moved = new Set(channels.map((c) => c.target.node));
  const morphed = new Set(channels.filter((c) => c.target.path === 'weights').map((c) => c.target.node));
  // A node of one primitive is three's Mesh itself; of several, a Group of Meshes that share the weights.
  const influences = (o) => {
    let found = o.morphTargetInfluences;
    if (!found) o.traverse((c) => { if (!found && c.morphTargetInfluences) found = c.morphTargetInfluences; });
    return found;
  };
  const names = {};
  for (const index of moved) names[index] = json.nodes[index].name;
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce);
  action.clampWhenFinished = true;
  const poses = [];
  for (const t of timeArgs.map(Number)) {
    // A LoopOnce action that reached its end stays paused there: start it again for each time.
    action.reset().play();
    mixer.setTime(t);
    const pose = {};
    for (const index of moved) {
      const o = nodes.get(index);
      if (!o) fail(`node ${index} is not in the scene`);
      pose[index] = [...o.quaternion.toArray(), ...o.position.toArray(), ...o.scale.toArray()];
    }
    const weights = {};
    for (const index of morphed) {
      const w = nodes.get(index) && influences(nodes.get(index));
      if (!w) fail(`node ${index} has no morph target influences`);
      weights[index] = [...w];
    }
    poses.push({ t, nodes: pose, weights });
  }
  console.log(JSON.stringify({ animations: gltf.animations.map((a) => a.name), images, names, poses }));
}, (e) => fail(e.message || String(e)));
