// Writes the version-2 golden clips (tests/data/v2/, tests/data/README.md) from the project's own asset
// assets/procedural_walk.bvh, with scalar tracks generated here, so that each one is reproducible from the
// repository alone:
//   animz_golden_clips OUT_DIR
// Run once, with the writer of the version it makes (commit 4d51663 for v2), when golden clips are added; the
// committed files, not this program's later output, are what golden_test checks.
#include <animz/compression/additive.h>
#include <animz/compression/compress.h>
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "../clip_surgery.h"

using namespace animz;
using namespace animz::offline;
using animz::test::first_joints;
using animz::test::frames;

namespace {

// Three scalar tracks over the clip's frames: an animated 1-component curve (a sine), an animated 3-component
// one (phase-shifted sines and a ramp), and a constant 2-component one.
std::vector<ScalarTrack> procedural_scalars(uint32_t frame_count) {
  ScalarTrack blink{"face/blink", 1, 0.001f, {}}, tint{"material/tint", 3, 0.0005f, {}}, held{"ik/weight", 2, 0.001f, {}};
  for (uint32_t f = 0; f < frame_count; ++f) {
    const float t = float(f) / 30.0f;
    blink.values.push_back(0.5f + 0.5f * std::sin(6.0f * t));
    tint.values.insert(tint.values.end(), {std::sin(2.0f * t), std::cos(3.0f * t), 0.25f * t});
    held.values.insert(held.values.end(), {0.75f, -0.125f});
  }
  return {blink, tint, held};
}

// Frame `f` held for `count` frames: every sub-track constant, nothing animated.
Clip held_frame(const Clip& c, uint32_t f, uint32_t count) {
  Clip out = frames(c, f, 1);
  out.frame_count = count;
  out.samples.clear();
  for (uint32_t i = 0; i < count; ++i)
    for (uint32_t j = 0; j < c.joint_count(); ++j) out.samples.push_back(c.at(f, j));
  return out;
}

Clip start_at(Clip c, double t) {
  c.start_time = t;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: animz_golden_clips OUT_DIR\n");
    return 2;
  }
  try {
    const std::filesystem::path out = argv[1];
    std::filesystem::create_directories(out);
    ImportOptions cm;
    cm.bvh_unit = 0.01f;  // the procedural walk is in centimetres
    // Named "procedural_walk" from "procedural_walk.bvh", as the CLI names it: the source is record 2 and the
    // name record 6 (a prefix of the source).
    Clip walk = import_bvh(std::string(ANIMZ_SOURCE_DIR) + "/assets/procedural_walk.bvh", cm).clips.at(0);
    walk.source = "procedural_walk.bvh";
    CompressSettings def;
    def.threads = 1;
    CompressSettings b16 = def, b26 = def, dropw = def, bare = def, vertex = def, aligned = def;
    b16.block_frames = 16;
    b26.block_frames = 26;
    dropw.block_frames = 16;
    dropw.rotation_format = RotationFormat::DropW;
    bare.embed_skeleton = false;
    vertex.metric = MetricKind::Vertex;
    aligned.page_aligned = true;
    aligned.block_frames = 16;

    Clip scalars = frames(walk, 0, 40);
    scalars.scalars = procedural_scalars(40);
    Clip scalars_only = frames(walk, 0, 24);
    scalars_only.skeleton = {};
    scalars_only.samples.clear();
    scalars_only.joint_error.clear();
    scalars_only.scalars = procedural_scalars(24);
    const Clip walk30 = frames(walk, 10, 30);
    const Clip additive = make_additive(walk30, std::vector<Transform>(walk.samples.begin(), walk.samples.begin() + walk.joint_count()),
                                        "golden additive");

    const struct {
      const char* name;
      Clip clip;
      CompressSettings settings;
    } clips[] = {
        {"walk_61f_b16", walk, b16},                                 // 4 blocks of 16, records 4 and 6
        {"walk_26f_b26", frames(walk, 0, 26), b26},                  // one block of 26 frames
        {"walk_33f_dropw", start_at(frames(walk, 10, 33), 10 / 30.0), dropw},  // drop W, 3 blocks, record 3
        {"walk_20f_noskeleton", frames(walk, 5, 20), bare},          // no skeleton (identity rest pose); auto: 1 block of 20
        {"walk_24f_vertex", frames(walk, 30, 24), vertex},           // record 5 (vertex metric, with figures)
        {"walk_40f_scalars", scalars, def},                          // record 7 beside the joints
        {"scalars_only_24f", scalars_only, def},                     // track type 1, no joints
        {"walk_30f_additive", additive, def},                        // additive flag, identity defaults; auto: 1 block of 30
        {"walk_1f", frames(walk, 0, 1), def},                        // one frame: nothing animated
        {"walk_20f_still", held_frame(walk, 12, 20), def},           // 20 frames of one pose: nothing animated
        {"walk_16f_aligned", first_joints(frames(walk, 0, 16), 4), aligned},  // blocks on 4 KiB pages
    };
    for (const auto& c : clips) {
      const std::vector<std::byte> bytes = compress(c.clip, c.settings);
      const std::string path = (out / (std::string(c.name) + ".animz")).string();
      write_file_atomic(path, bytes);
      std::printf("%s: %zu bytes\n", path.c_str(), bytes.size());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "animz_golden_clips: %s\n", e.what());
    return 1;
  }
  return 0;
}
