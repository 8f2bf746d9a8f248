// Writes the fuzz seed corpus: small real compressed clips made by the project's own code, from the committed
// procedural walk (assets/procedural_walk.bvh) and the CMU capture 01_01.bvh (Debian assimp-testmodels).
//   animz_fuzz_seeds OUT_DIR      (docs/fuzzing.md; the committed seeds are in tests/fuzz/corpus/)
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

Clip with_threshold(Clip c, float threshold) {
  for (JointError& e : c.joint_error) e.threshold = threshold;
  return c;
}

// Scalar tracks of every kind the format has: animated at 1 and 4 components (one of them so fine that the
// compressor keeps raw float32 samples), constant, and default (0 throughout).
std::vector<ScalarTrack> seed_scalars(uint32_t frame_count) {
  ScalarTrack wave{"face/smile", 1, 0.001f, {}}, fine{"material/rgba", 4, 1e-9f, {}}, held{"ik/pole", 2, 0.001f, {}},
      zero{"face/frown", 1, 0.001f, {}};
  for (uint32_t f = 0; f < frame_count; ++f) {
    const float t = float(f) / 30.0f;
    wave.values.push_back(0.5f + 0.5f * std::sin(5.0f * t));
    fine.values.insert(fine.values.end(), {std::sin(7.0f * t), std::cos(2.0f * t), 1e3f * t, -0.5f * t * t});
    held.values.insert(held.values.end(), {0.5f, -2.0f});
    zero.values.push_back(0.0f);
  }
  return {wave, fine, held, zero};
}

Clip with_scalars(Clip c) {
  c.scalars = seed_scalars(c.frame_count);
  return c;
}

Clip scalars_only(Clip c) {
  c.skeleton = {};
  c.samples.clear();
  c.joint_error.clear();
  return with_scalars(c);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: animz_fuzz_seeds OUT_DIR\n");
    return 2;
  }
  try {
    const std::filesystem::path out = argv[1];
    std::filesystem::create_directories(out);
    ImportOptions cm;
    cm.bvh_unit = 0.01f;  // the procedural walk is in centimetres
    const Clip walk = import_bvh(std::string(ANIMZ_SOURCE_DIR) + "/assets/procedural_walk.bvh", cm).clips.at(0);
    const Clip cmu = import_bvh("/usr/share/assimp/models/BVH/01_01.bvh").clips.at(0);
    CompressSettings def, dropw, bare, aligned;
    def.threads = dropw.threads = bare.threads = aligned.threads = 1;
    dropw.rotation_format = RotationFormat::DropW;
    bare.embed_skeleton = false;
    aligned.page_aligned = true;
    const struct {
      const char* name;
      Clip clip;
      CompressSettings settings;
    } seeds[] = {
        {"walk_1f", frames(walk, 0, 1), def},
        {"walk_17f", frames(walk, 0, 17), def},
        {"walk_33f_dropw", frames(walk, 10, 33), dropw},
        {"walk_20f_noskeleton", frames(walk, 5, 20), bare},
        {"walk_16f_aligned", first_joints(frames(walk, 0, 16), 4), aligned},
        {"walk_24f_1cm", with_threshold(frames(walk, 30, 24), 0.01f), def},
        {"cmu_5j_20f_fine", with_threshold(first_joints(frames(cmu, 100, 20), 5), 1e-6f), def},
        {"cmu_1j_40f", first_joints(frames(cmu, 0, 40), 1), def},
        {"walk_33f_scalars", with_scalars(first_joints(frames(walk, 0, 33), 3)), def},  // record 7, a 1-frame last block
        {"scalars_only_18f", scalars_only(frames(walk, 0, 18)), def},  // track type 1, no joints
    };
    for (const auto& s : seeds) {
      const std::vector<std::byte> bytes = compress(s.clip, s.settings);
      const std::string path = (out / (std::string(s.name) + ".animz")).string();
      write_file_atomic(path, bytes);
      std::printf("%s: %zu bytes\n", path.c_str(), bytes.size());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "animz_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
