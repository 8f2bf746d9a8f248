// Small glTF files written by a test: accessors over one buffer, base64 data URIs, GLB, a scratch folder.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace animz::test {

// A scratch directory for generated files, removed afterwards.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    static int counter = 0;
    path = std::filesystem::temp_directory_path() /
           ("animz_gltf_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string p = (path / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
};

// A glTF's buffer, buffer views and accessors; json() wraps them around a body (nodes, meshes, ...).
struct Builder {
  std::string bin;
  std::vector<std::string> views, accessors;

  int add(const void* data, size_t bytes, int component, size_t count, const char* type,
          const std::string& extra = "") {
    while (bin.size() % 4) bin.push_back('\0');
    views.push_back("{\"buffer\":0,\"byteOffset\":" + std::to_string(bin.size()) +
                    ",\"byteLength\":" + std::to_string(bytes) + "}");
    bin.append(static_cast<const char*>(data), bytes);
    accessors.push_back("{\"bufferView\":" + std::to_string(views.size() - 1) +
                        ",\"componentType\":" + std::to_string(component) + ",\"count\":" + std::to_string(count) +
                        ",\"type\":\"" + type + "\"" + extra + "}");
    return int(accessors.size() - 1);
  }
  int floats(const std::vector<float>& v, const char* type, size_t width) {
    return add(v.data(), v.size() * 4, 5126, v.size() / width, type);
  }
  int ubytes(const std::vector<uint8_t>& v, const char* type, size_t width) {
    return add(v.data(), v.size(), 5121, v.size() / width, type);
  }
  int ushorts(const std::vector<uint16_t>& v) { return add(v.data(), v.size() * 2, 5123, v.size(), "SCALAR"); }

  // A sparse accessor: count elements of zeros, with those at indices replaced by values.
  int sparse(size_t count, const char* type, const std::vector<uint16_t>& indices, const std::vector<float>& values) {
    const int at = ushorts(indices);
    const int data = floats(values, type, values.size() / indices.size());
    accessors.pop_back();
    accessors.pop_back();
    accessors.push_back("{\"componentType\":5126,\"count\":" + std::to_string(count) + ",\"type\":\"" + type +
                        "\",\"sparse\":{\"count\":" + std::to_string(indices.size()) +
                        ",\"indices\":{\"bufferView\":" + std::to_string(at) +
                        ",\"componentType\":5123},\"values\":{\"bufferView\":" + std::to_string(data) + "}}}");
    return int(accessors.size() - 1);
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
    return s;
  }
  std::string json(const std::string& body, const std::string& uri) const {
    std::string buffer =
        "{\"byteLength\":" + std::to_string(bin.size()) + (uri.empty() ? "" : ",\"uri\":\"" + uri + "\"") + "}";
    return "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[" + buffer + "],\"bufferViews\":[" + join(views) +
           "],\"accessors\":[" + join(accessors) + "]," + body + "}";
  }
};

inline std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    const uint32_t n = uint32_t(uint8_t(in[i])) << 16 | (i + 1 < in.size() ? uint32_t(uint8_t(in[i + 1])) << 8 : 0) |
                       (i + 2 < in.size() ? uint32_t(uint8_t(in[i + 2])) : 0);
    out += k[n >> 18 & 63];
    out += k[n >> 12 & 63];
    out += i + 1 < in.size() ? k[n >> 6 & 63] : '=';
    out += i + 2 < in.size() ? k[n & 63] : '=';
  }
  return out;
}

inline std::string glb(const std::string& json, std::string bin) {
  std::string j = json;
  while (j.size() % 4) j.push_back(' ');
  while (bin.size() % 4) bin.push_back('\0');
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  return "glTF" + u32(2) + u32(uint32_t(12 + 8 + j.size() + 8 + bin.size())) + u32(uint32_t(j.size())) + "JSON" + j +
         u32(uint32_t(bin.size())) + std::string("BIN\0", 4) + bin;
}

}  // namespace animz::test
