// animz_make_assets [DIR]: writes the project's generated assets (assets/procedural.h) into DIR, by default the
// source tree's assets/ folder. Run it after changing the generator, then commit the files it wrote.
#include <fstream>
#include <iostream>
#include <string>

#include "procedural.h"

int main(int argc, char** argv) {
  if (argc > 2 || (argc == 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help"))) {
    std::cerr << "usage: animz_make_assets [DIR]   (default DIR: " ANIMZ_ASSETS_DIR ")\n";
    return argc > 2 ? 2 : 0;
  }
  const std::string dir = argc == 2 ? argv[1] : ANIMZ_ASSETS_DIR;
  for (const animz::assets::Asset& asset : animz::assets::all()) {
    const std::string path = dir + "/" + asset.file;
    const std::string text = asset.make();
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out.flush()) {
      std::cerr << "animz_make_assets: cannot write " << path << "\n";
      return 1;
    }
    std::cout << "wrote " << path << " (" << text.size() << " bytes)\n";
  }
  return 0;
}
