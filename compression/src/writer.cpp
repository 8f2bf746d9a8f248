#include <animz/runtime/checksum.h>
#include <animz/runtime/clip_view.h>

#include <cstring>
#include <string_view>

#include "codec.h"

namespace animz::codec {

using namespace format;

namespace {

struct ByteWriter {
  std::vector<std::byte> out;
  template <typename T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
  }
  template <typename T>
  void set(size_t at, const T& v) {
    std::memcpy(out.data() + at, &v, sizeof(T));
  }
  void align(size_t to) { out.resize((out.size() + to - 1) / to * to, std::byte{0}); }
};

void put_bits(std::vector<std::byte>& bytes, size_t base, uint32_t index, uint32_t value) {
  bytes[base + index / 4] |= std::byte(uint8_t(value << ((index % 4) * 2)));
}

}  // namespace

std::vector<std::byte> write_file(const Plan& plan, const Clip& clip, const CompressSettings& settings,
                                  const std::vector<std::vector<uint8_t>>& blocks) {
  ByteWriter w;
  w.out.resize(kHeaderSize);
  uint32_t animated = 0, constant = 0, const_rot = 0;
  for (const TrackPlan& s : plan.sub) {
    animated += s.kind == kAnimated;
    constant += s.kind == kConstant;
  }
  const uint32_t sub_tracks = plan.joints * 3;

  const size_t kinds = w.out.size();
  w.out.resize(kinds + (sub_tracks * 2 + 7) / 8);
  for (uint32_t i = 0; i < sub_tracks; ++i) put_bits(w.out, kinds, i, plan.sub[i].kind);
  w.align(4);

  for (uint32_t i = 0; i < sub_tracks; ++i) const_rot += plan.sub[i].kind == kConstant && i % 3 == kRotation;
  const size_t drops = w.out.size();
  w.out.resize(drops + (const_rot * 2 + 7) / 8);
  for (uint32_t i = 0, r = 0; i < sub_tracks; ++i)
    if (plan.sub[i].kind == kConstant && i % 3 == kRotation) put_bits(w.out, drops, r++, plan.sub[i].dropped);
  w.align(4);

  for (const TrackPlan& s : plan.sub)
    if (s.kind == kConstant)
      for (float v : s.value) w.put(v);
  for (uint32_t i : plan.animated) {
    const TrackPlan& s = plan.sub[i];
    for (uint32_t c = 0; c < clip_range_components(plan.flags, i % 3); ++c) {
      w.put(s.range_min[c]);
      w.put(s.range_extent[c]);
    }
  }
  const size_t index = w.out.size();
  w.out.resize(index + size_t(plan.blocks) * 8 + 4);

  uint32_t skeleton = 0;
  std::vector<std::string_view> names;
  for (const std::string& n : clip.skeleton.names) names.push_back(n);
  if (settings.embed_skeleton) {
    w.align(4);
    skeleton = uint32_t(w.out.size());
    for (int32_t p : clip.skeleton.parents) w.put(p);
    for (const Transform& t : clip.skeleton.rest) w.put(t);
    for (const std::string& n : clip.skeleton.names) {
      const uint16_t len = uint16_t(std::min<size_t>(n.size(), 65535));
      w.put(len);
      w.out.insert(w.out.end(), reinterpret_cast<const std::byte*>(n.data()),
                   reinterpret_cast<const std::byte*>(n.data()) + len);
    }
  }
  const size_t block_align = settings.page_aligned ? kPageSize : 4;
  w.align(block_align);
  const uint32_t metadata_size = uint32_t(w.out.size());

  for (uint32_t b = 0; b < plan.blocks; ++b) {
    w.set(index + b * 4, uint32_t(w.out.size()));
    const size_t start = w.out.size();
    w.out.insert(w.out.end(), reinterpret_cast<const std::byte*>(blocks[b].data()),
                 reinterpret_cast<const std::byte*>(blocks[b].data()) + blocks[b].size());
    if (b + 1 < plan.blocks) w.align(block_align);
    w.set(index + (plan.blocks + 1) * 4 + b * 4, checksum(w.out.data() + start, w.out.size() - start));
  }
  w.set(index + plan.blocks * 4, uint32_t(w.out.size()));
  if (w.out.size() > 0xffffffffu) throw Error(clip.name + ": the compressed clip exceeds 4 GiB");

  std::memcpy(w.out.data() + kMagicOffset, kMagic, 4);
  w.set(kVersionOffset, kVersion);
  w.set(kHeaderSizeOffset, uint16_t(kHeaderSize));
  w.set(kFlagsOffset, plan.flags | (settings.embed_skeleton ? kFlagSkeleton : 0u));
  w.set(kJointCountOffset, plan.joints);
  w.set(kFrameCountOffset, plan.frames);
  w.set(kSampleRateOffset, clip.sample_rate);
  w.set(kBlockCountOffset, plan.blocks);
  w.set(kAnimatedCountOffset, animated);
  w.set(kConstantCountOffset, constant);
  w.set(kMetadataSizeOffset, metadata_size);
  w.set(kFileSizeOffset, uint64_t(w.out.size()));
  w.set(kSkeletonHashOffset, skeleton_hash(names, clip.skeleton.parents, clip.skeleton.rest));
  w.set(kSkeletonOffset, skeleton);
  w.set(kMetadataChecksumOffset, metadata_checksum(w.out.data(), metadata_size));
  return std::move(w.out);
}

}  // namespace animz::codec
