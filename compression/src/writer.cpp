#include <animz/runtime/checksum.h>
#include <animz/runtime/detail/header_layout.h>
#include <animz/runtime/clip_view.h>

#include <algorithm>
#include <cstring>
#include <optional>
#include <string_view>

#include "codec.h"

namespace animz::offline::codec {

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

void put_varint(ByteWriter& w, uint32_t v) {
  for (; v >= 0x80; v >>= 7) w.put(uint8_t(v | 0x80));
  w.put(uint8_t(v));
}

void put_record(ByteWriter& w, uint8_t tag, const void* data, size_t size) {
  w.put(tag);
  put_varint(w, uint32_t(size));
  w.out.insert(w.out.end(), static_cast<const std::byte*>(data), static_cast<const std::byte*>(data) + size);
}

// Record 5's body (FORMAT.md): u8 metric code, then with figures f32 largest error (metres) and, for the mesh
// metric, u32 vertex and u16 joint, else u16 joint.
std::vector<std::byte> metric_body(const MetricRecord& m) {
  ByteWriter w;
  w.put(uint8_t(m.kind));
  if (m.has_figures) {
    w.put(m.max_error);
    if (m.kind == MetricKind::Mesh) w.put(m.vertex);
    w.put(uint16_t(m.joint));
  }
  return std::move(w.out);
}

}  // namespace

std::vector<std::byte> write_file(const Plan& plan, const Clip& clip, const CompressSettings& settings,
                                  const std::vector<std::vector<uint8_t>>& blocks, const MetricRecord* metric,
                                  const ScalarParts& scalars) {
  ByteWriter w;
  w.out.resize(v2::kHeaderSize);

  // Metadata records: what the clip is and where it came from, then the skeleton it was made for.
  std::vector<std::string_view> names;
  for (const std::string& n : clip.skeleton.names) names.push_back(n);
  const uint64_t hash = skeleton_hash(names, clip.skeleton.parents, clip.skeleton.rest);
  auto text = [&w](uint8_t tag, const std::string& s) {
    if (!s.empty()) put_record(w, tag, s.data(), std::min<size_t>(s.size(), 65535));
  };
  // A clip named after its file (BVH, sjson: "walk" from "walk.bvh") names itself by a prefix of the source's name.
  const size_t name_size = std::min<size_t>(clip.name.size(), 65535);
  const bool prefix = name_size > 0 && clip.source.size() <= 65535 && clip.source.compare(0, name_size, clip.name, 0, name_size) == 0;
  if (!prefix) text(v2::kClipName, clip.name);
  text(v2::kSourceName, clip.source);
  if (prefix) {
    ByteWriter n;
    put_varint(n, uint32_t(name_size));
    put_record(w, v2::kNamePrefix, n.out.data(), n.out.size());
  }
  if (clip.start_time != 0.0) put_record(w, v2::kStartTime, &clip.start_time, 8);
  put_record(w, v2::kSkeletonHash, &hash, 8);
  if (metric) {
    const std::vector<std::byte> body = metric_body(*metric);
    put_record(w, v2::kMetric, body.data(), body.size());
  }
  if (!scalars.record.empty()) {  // the scalar tracks, then where each block's scalar part starts in it
    std::vector<uint8_t> body = scalars.record;
    for (uint32_t b = 0; b < plan.blocks; ++b) {
      const uint32_t at = uint32_t(blocks[b].size());
      body.insert(body.end(), reinterpret_cast<const uint8_t*>(&at), reinterpret_cast<const uint8_t*>(&at) + 4);
    }
    put_record(w, v2::kScalarTracks, body.data(), body.size());
  }
  w.put(uint8_t(v2::kEnd));

  uint32_t const_rot = 0;
  const uint32_t sub_tracks = plan.joints * 3;
  const size_t kinds = w.out.size();
  w.out.resize(kinds + (sub_tracks * 2 + 7) / 8);
  for (uint32_t i = 0; i < sub_tracks; ++i) put_bits(w.out, kinds, i, plan.sub[i].kind);

  for (uint32_t i = 0; i < sub_tracks; ++i) const_rot += plan.sub[i].kind == kConstant && i % 3 == kRotation;
  const size_t drops = w.out.size();
  w.out.resize(drops + (const_rot * 2 + 7) / 8);
  for (uint32_t i = 0, r = 0; i < sub_tracks; ++i)
    if (plan.sub[i].kind == kConstant && i % 3 == kRotation) put_bits(w.out, drops, r++, plan.sub[i].dropped);

  for (const TrackPlan& s : plan.sub)
    if (s.kind == kConstant)
      for (float v : s.value) w.put(v);
  // Clip ranges: every rotation's u16 codes, then every translation's and scale's floats, in file order.
  for (uint32_t i : plan.animated)
    for (uint32_t c = 0; i % 3 == kRotation && c < clip_range_components(plan.flags, i % 3); ++c) {
      w.put(plan.sub[i].range_code[c][0]);
      w.put(plan.sub[i].range_code[c][1]);
    }
  for (uint32_t i : plan.animated)
    for (uint32_t c = 0; i % 3 != kRotation && c < 3; ++c) {
      w.put(plan.sub[i].range_min[c]);
      w.put(plan.sub[i].range_extent[c]);
    }
  // Block index: the starts of blocks 1 .. n-1, then n checksums.
  const size_t starts = w.out.size(), sums = starts + (size_t(plan.blocks) - 1) * 4;
  w.out.resize(sums + size_t(plan.blocks) * 4);

  const bool skeleton = settings.embed_skeleton && plan.joints > 0;
  if (skeleton) {
    for (int32_t p : clip.skeleton.parents) w.put(p);
    for (const Transform& t : clip.skeleton.rest) w.put(t);
    for (const std::string& n : clip.skeleton.names) {
      const uint16_t len = uint16_t(std::min<size_t>(n.size(), 65535));
      w.put(len);
      w.out.insert(w.out.end(), reinterpret_cast<const std::byte*>(n.data()),
                   reinterpret_cast<const std::byte*>(n.data()) + len);
    }
  }
  const size_t block_align = settings.page_aligned ? kPageSize : 1;
  w.align(block_align);
  const uint32_t metadata_size = uint32_t(w.out.size());

  for (uint32_t b = 0; b < plan.blocks; ++b) {
    if (b > 0) w.set(starts + (b - 1) * 4, uint32_t(w.out.size()));
    const size_t start = w.out.size();
    w.out.insert(w.out.end(), reinterpret_cast<const std::byte*>(blocks[b].data()),
                 reinterpret_cast<const std::byte*>(blocks[b].data()) + blocks[b].size());
    if (!scalars.parts.empty())
      w.out.insert(w.out.end(), reinterpret_cast<const std::byte*>(scalars.parts[b].data()),
                   reinterpret_cast<const std::byte*>(scalars.parts[b].data()) + scalars.parts[b].size());
    if (b + 1 < plan.blocks) w.align(block_align);
    w.set(sums + b * 4, checksum(w.out.data() + start, w.out.size() - start));
  }
  if (w.out.size() > 0xffffffffu) throw Error(clip.name + ": the compressed clip exceeds 4 GiB");

  std::memcpy(w.out.data() + v2::kMagicOffset, kMagic, 4);
  w.set(v2::kVersionOffset, kVersion);
  const uint32_t flags = plan.flags | (skeleton ? kFlagSkeleton : 0u) | (clip.additive ? kFlagAdditive : 0u);
  w.set(v2::kFlagsOffset, uint16_t(flags));
  w.set(v2::kTrackTypeOffset, uint8_t(plan.joints == 0 ? kScalarsOnly : kTransforms));
  w.set(v2::kBlockFramesOffset, uint8_t(plan.block_frames));
  w.set(v2::kJointCountOffset, uint16_t(plan.joints));
  w.set(v2::kFrameCountOffset, plan.frames);
  w.set(v2::kSampleRateOffset, clip.sample_rate);
  w.set(v2::kMetadataSizeOffset, metadata_size);
  w.set(v2::kFileSizeOffset, uint32_t(w.out.size()));
  w.set(v2::kMetadataChecksumOffset, metadata_checksum(w.out.data(), metadata_size));
  return std::move(w.out);
}

}  // namespace animz::offline::codec

namespace animz::offline {

using namespace format;

std::optional<MetricRecord> read_metric_record(const ClipView& view) {
  if (view.version() < 2) return std::nullopt;
  const std::byte* p = view.data();
  const uint64_t end = view.metadata_size();
  auto u8 = [&](uint64_t at) { return std::to_integer<uint8_t>(p[at]); };
  // ClipView::open has checked the list: tags, lengths within the metadata, the end tag.
  for (uint64_t at = v2::kHeaderSize; at < end && u8(at) != v2::kEnd;) {
    const uint8_t tag = u8(at++);
    uint64_t len = 0;
    for (uint32_t shift = 0; at < end && shift < 35; shift += 7) {
      const uint8_t b = u8(at++);
      len |= uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) break;
    }
    if (tag != v2::kMetric) {
      at += len;
      continue;
    }
    if (len < 1 || len > end - at) return std::nullopt;
    MetricRecord m;
    const uint8_t code = u8(at);
    if (code != uint8_t(MetricKind::Joint) && code != uint8_t(MetricKind::Vertex) && code != uint8_t(MetricKind::Mesh))
      return std::nullopt;
    m.kind = MetricKind(code);
    const uint64_t figures = m.kind == MetricKind::Mesh ? 10 : 6;
    if (len >= 1 + figures) {
      m.has_figures = true;
      uint16_t joint = 0;
      std::memcpy(&m.max_error, p + at + 1, 4);
      if (m.kind == MetricKind::Mesh) std::memcpy(&m.vertex, p + at + 5, 4);
      std::memcpy(&joint, p + at + figures - 1, 2);
      m.joint = joint;
    }
    return m;
  }
  return std::nullopt;
}

}  // namespace animz::offline
