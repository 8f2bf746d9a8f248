# animz: shared by run.sh and test.sh (sourced, not run): installs the Debian packages the project needs, checks
# that the data packages' files are really on disk, and configures + builds a CMake build directory.
#
#   source scripts/setup.sh
#   animz_setup                        # packages, data and the npm glTF clients; fast when all are there
#   animz_build DIR [CMAKE_ARGS...]    # configure and build DIR with -j$ANIMZ_JOBS (default 2)
#
# Only Debian 12 (apt-get, dpkg) is supported; run as root (or with sudo available).

# Headers and tools for the libraries, the tests, the viewer (GLFW, OSMesa for headless rendering, Dear ImGui,
# stb) and an X server for the viewer's windowed mode.
# CLI11 is the command line parser of tools/cli.cpp; nlohmann/json writes the tools' --json output.
ANIMZ_BUILD_PACKAGES=(build-essential cmake pkg-config libglm-dev libtinygltf-dev doctest-dev libglfw3-dev
  libosmesa6-dev libimgui-dev libstb-dev xvfb xauth libcli11-dev nlohmann-json3-dev)
# Real clips the tests and run.sh read: CMU and other motion capture (BVH), and Castle Game Engine's glTF
# characters, which live under /usr/share/doc.
ANIMZ_DATA_PACKAGES=(assimp-testmodels castle-game-engine-doc)
# For each data package: a file that must exist once it is installed, and the tree to exempt from dpkg
# path-exclude rules (minimal and container images often exclude /usr/share/doc/*).
declare -A ANIMZ_DATA_PROBE=(
  [assimp-testmodels]=/usr/share/assimp/models/BVH/01_01.bvh
  [castle-game-engine-doc]=/usr/share/doc/castle-game-engine-doc/examples/animations/play_animation/data/gltf_knight/knight.gltf
)
declare -A ANIMZ_DATA_TREE=(
  [assimp-testmodels]=/usr/share/assimp
  [castle-game-engine-doc]=/usr/share/doc/castle-game-engine-doc
)
ANIMZ_JOBS=${ANIMZ_JOBS:-2}
# glTF clients from the ecosystem that tests/cli_gltf_test.cpp runs on `animz decompress --into` output under node:
# the Khronos validator and three.js (GLTFLoader). Installed by npm into ANIMZ_NPM_DIR, outside the source tree and
# never committed; tests/CMakeLists.txt reads the same default. Versions pinned so that a run is repeatable.
ANIMZ_NPM_DIR=${ANIMZ_NPM_DIR:-${HOME:-/root}/.cache/animz/npm}
ANIMZ_NPM_PACKAGES=(gltf-validator@2.0.0-dev.3.10 three@0.187.0)

animz_say() { printf '[animz] %s\n' "$*"; }
animz_die() { printf '[animz] error: %s\n' "$*" >&2; exit 1; }

# Prints the packages of "$@" that dpkg does not list as installed.
animz_missing_packages() {
  local p
  for p in "$@"; do
    [[ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" == "install ok installed" ]] || echo "$p"
  done
}

# Runs apt-get as root: directly when we are root, else through sudo.
animz_apt_get() {
  if [[ $EUID -eq 0 ]]; then
    DEBIAN_FRONTEND=noninteractive apt-get "$@"
  elif command -v sudo >/dev/null; then
    sudo DEBIAN_FRONTEND=noninteractive apt-get "$@"
  else
    animz_die "installing packages needs root: run as root, or run: apt-get $*"
  fi
}

ANIMZ_APT_UPDATED=0
animz_apt_update_once() {
  if [[ $ANIMZ_APT_UPDATED -eq 0 ]]; then
    animz_say "apt-get update"
    animz_apt_get update -q
    ANIMZ_APT_UPDATED=1
  fi
}

# dpkg options that keep every data package's tree even where a dpkg.cfg.d rule excludes it. dpkg applies
# command-line filters after those in its config files, and the last matching filter wins.
animz_path_includes() {
  local p
  for p in "${ANIMZ_DATA_PACKAGES[@]}"; do
    printf -- '-o\nDpkg::Options::=--path-include=%s/*\n' "${ANIMZ_DATA_TREE[$p]}"
  done
}

# The path-exclude rules in dpkg's configuration, if any.
animz_dpkg_excludes() {
  grep -hs '^[[:space:]]*path-exclude' /etc/dpkg/dpkg.cfg /etc/dpkg/dpkg.cfg.d/* || true
}

animz_setup() {
  command -v dpkg-query >/dev/null || animz_die "dpkg-query not found: animz's setup supports Debian 12 only;
  install by hand: ${ANIMZ_BUILD_PACKAGES[*]} ${ANIMZ_DATA_PACKAGES[*]}"
  local -a includes missing broken=()
  mapfile -t includes < <(animz_path_includes)

  mapfile -t missing < <(animz_missing_packages "${ANIMZ_BUILD_PACKAGES[@]}" "${ANIMZ_DATA_PACKAGES[@]}")
  if [[ ${#missing[@]} -eq 0 ]]; then
    animz_say "packages: all ${#ANIMZ_BUILD_PACKAGES[@]} build and ${#ANIMZ_DATA_PACKAGES[@]} data packages are installed"
  else
    animz_say "packages: installing ${missing[*]}"
    animz_apt_update_once
    animz_apt_get install -y -q --no-install-recommends "${includes[@]}" "${missing[@]}"
  fi

  # A data package can be installed with its files missing, when dpkg was told to exclude their paths.
  local p
  for p in "${ANIMZ_DATA_PACKAGES[@]}"; do
    [[ -e "${ANIMZ_DATA_PROBE[$p]}" ]] || broken+=("$p")
  done
  if [[ ${#broken[@]} -gt 0 ]]; then
    animz_say "data: ${broken[*]} installed but its files are missing (e.g. ${ANIMZ_DATA_PROBE[${broken[0]}]})"
    local excludes
    excludes=$(animz_dpkg_excludes)
    if [[ -n "$excludes" ]]; then
      animz_say "data: dpkg is configured to drop these paths (/etc/dpkg/dpkg.cfg.d/):"
      printf '         %s\n' "$excludes"
    fi
    animz_say "data: reinstalling ${broken[*]} with --path-include for their files"
    animz_apt_update_once
    animz_apt_get install -y -q --reinstall --no-install-recommends "${includes[@]}" "${broken[@]}"
    for p in "${broken[@]}"; do
      [[ -e "${ANIMZ_DATA_PROBE[$p]}" ]] || animz_die "data: ${ANIMZ_DATA_PROBE[$p]} is still missing after
  reinstalling $p. Remove the path-exclude rule that covers ${ANIMZ_DATA_TREE[$p]} (see /etc/dpkg/dpkg.cfg.d/),
  then run: apt-get install --reinstall $p"
    done
  fi
  animz_say "data: BVH clips in /usr/share/assimp/models/BVH, glTF characters in ${ANIMZ_DATA_TREE[castle-game-engine-doc]}/examples"
  animz_npm_setup
}

# The npm packages of ANIMZ_NPM_PACKAGES in ANIMZ_NPM_DIR, and node and npm for them (Debian: nodejs npm). Never
# fatal: without them the glTF client tests skip with a message saying what is missing.
animz_npm_setup() {
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    animz_say "npm: node or npm is missing: installing Debian's nodejs npm"
    animz_apt_update_once
    if ! animz_apt_get install -y -q --no-install-recommends nodejs npm; then
      animz_say "npm: could not install nodejs npm: the glTF client tests will skip"
      return 0
    fi
  fi
  local p missing=()
  for p in "${ANIMZ_NPM_PACKAGES[@]}"; do
    grep -qs "\"version\": \"${p##*@}\"" "$ANIMZ_NPM_DIR/node_modules/${p%@*}/package.json" || missing+=("$p")
  done
  if [[ ${#missing[@]} -eq 0 ]]; then
    animz_say "npm: ${ANIMZ_NPM_PACKAGES[*]} are in $ANIMZ_NPM_DIR"
    return 0
  fi
  animz_say "npm: installing ${ANIMZ_NPM_PACKAGES[*]} into $ANIMZ_NPM_DIR"
  mkdir -p "$ANIMZ_NPM_DIR"
  # All of them at once: npm prunes what an install does not name.
  if ! npm install --prefix "$ANIMZ_NPM_DIR" --no-audit --no-fund --loglevel=error "${ANIMZ_NPM_PACKAGES[@]}"; then
    animz_say "npm: the install failed (no network?): the glTF client tests will skip"
  fi
  return 0
}

# animz_build DIR [CMAKE_ARGS...]: configures (again, so changed arguments take effect) and builds DIR.
animz_build() {
  local dir=$1
  shift
  animz_say "configure $dir: cmake $*"
  mkdir -p "$dir"
  # The configure chatter goes to a log, shown only when configuring fails.
  cmake -S . -B "$dir" "$@" >"$dir/animz-configure.log" 2>&1 ||
    { cat "$dir/animz-configure.log"; animz_die "cmake configure of $dir failed"; }
  animz_say "build $dir with -j$ANIMZ_JOBS"
  cmake --build "$dir" -j"$ANIMZ_JOBS"
}

# animz_timed NAME COMMAND...: runs COMMAND and records how long it took in ANIMZ_TIMES.
ANIMZ_TIMES=()
animz_timed() {
  local name=$1 start=$SECONDS
  shift
  "$@"
  ANIMZ_TIMES+=("$(printf '%-28s %4ds' "$name" $((SECONDS - start)))")
}
animz_print_times() {
  animz_say "time per step:"
  printf '         %s\n' "${ANIMZ_TIMES[@]}"
}
