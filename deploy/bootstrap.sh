#!/usr/bin/env bash
# Installs every Debian 12 package that rotorguard's build, tests and demo need.
# Idempotent: when everything is present it prints nothing and exits 0.
# Must run as root (or with sudo available) on a minimal Debian 12.
set -euo pipefail

PACKAGES=(
  # toolchain; clang and its runtimes for the sanitizer and libFuzzer builds;
  # libomp-14-dev: SUNDIALS' CMake config asks for OpenMP, which gcc has in
  # libgomp but clang finds only with LLVM's libomp ("Could NOT find OpenMP_CXX"
  # when deploy/test.sh configures build-san/ with clang)
  build-essential cmake ninja-build pkg-config git ca-certificates clang libclang-rt-14-dev libomp-14-dev
  # file: CPack's DEB generator (package_test) looks at every packaged file
  # with it for dpkg-shlibdeps ("CPackDeb: file utility is not available")
  file
  # middleware: Fast DDS 2.9 + IDL generator (needs a JRE) + CLI tools
  # (fastdds, a python3 script: `fastdds shm clean` after the tests' SIGKILLs;
  # fast-discovery-server for the multi-host test)
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools python3
  # Cyclone DDS 0.10 (C API and its IDL compiler /usr/bin/idlc, C generator
  # only), another vendor's DDS on the same wire
  cyclonedds-dev cyclonedds-tools
  # numerics
  libsundials-dev libeigen3-dev
  # config, logging, CLI, JSON, containers
  libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev nlohmann-json3-dev libboost-dev
  # storage
  libsqlite3-dev sqlite3 libsqlitecpp-dev zlib1g-dev libzstd-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # process tooling used by tests: ip (network namespaces) and tc (netem) of
  # iproute2; nft drops packets on the network-fault test's links; openssl
  # makes DDS Security's certificates (deploy/security/make_pki.sh); procps
  # (ps, pgrep) to look at a run's processes, which a minimal Debian lacks
  procps iproute2 nftables openssl
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "bootstrap: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
echo "bootstrap: installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "bootstrap: done"
