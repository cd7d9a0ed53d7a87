#!/usr/bin/env bash
# Installs everything gnssray needs on Debian 12, as root. Idempotent: packages already
# present are left alone, and a second run changes nothing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates curl
  libeigen3-dev libgeographiclib-dev geographiclib-tools
  libproj-dev proj-data proj-bin
  libpcl-dev libvtk9-dev
  liboctomap-dev
  libembree-dev libtbb-dev
  zlib1g-dev
  libcairo2-dev libpng-dev fonts-dejavu-core nlohmann-json3-dev libsimdjson-dev
  libgdal-dev gdal-bin libnanoflann-dev libcli11-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  clang clang-format libclang-rt-14-dev
  python3 python3-numpy python3-dev python3-venv python3-pip
  locales
  chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present" >&2
fi

# A decimal-comma locale, so the tests can prove that parsing never depends on the locale.
if ! locale -a 2>/dev/null | grep -qi '^de_DE\.utf-\?8$'; then
  sed -i 's/^# *\(de_DE.UTF-8 UTF-8\)/\1/' /etc/locale.gen
  grep -q '^de_DE.UTF-8 UTF-8' /etc/locale.gen || echo 'de_DE.UTF-8 UTF-8' >> /etc/locale.gen
  locale-gen >/dev/null
fi

# LAZ support is built from the Rust crate `laz` by cargo. Debian's cargo (0.66) cannot use the
# crates.io sparse index, so use a cargo >= 1.68: the one on the machine (rustup's in ~/.cargo/bin)
# when there is one, else Debian 12's newer toolchain packages cargo-web and rustc-web.
cargo_ok() {
  command -v cargo >/dev/null 2>&1 || return 1
  local v major minor
  v=$(cargo --version 2>/dev/null | awk '{print $2}')
  major=${v%%.*}
  minor=${v#*.}
  minor=${minor%%.*}
  [[ "$major" =~ ^[0-9]+$ && "$minor" =~ ^[0-9]+$ ]] || return 1
  [[ "$major" -gt 1 || ( "$major" -eq 1 && "$minor" -ge 68 ) ]]
}
export PATH="$HOME/.cargo/bin:$PATH"
if cargo_ok; then
  echo "setup: using $(cargo --version)" >&2
else
  echo "setup: no cargo >= 1.68 found; installing Debian's cargo-web and rustc-web" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends cargo-web rustc-web
  cargo_ok || { echo "setup: cargo is still older than 1.68; build with -DGNSSRAY_WITH_LAZ=OFF" >&2; exit 1; }
  echo "setup: using $(cargo --version)" >&2
fi

# The Python package (docs/python.md): Debian's pip refuses to install into the system Python
# (PEP 668), so the PyPI packages go into a virtual environment at a fixed place, made from
# Debian's python3. The build finds nanobind there (cmake/python.cmake) and ctest runs pytest
# with it. A second run only checks that every package imports.
venv=${GNSSRAY_VENV:-/opt/gnssray-venv}
python_packages=(scikit-build-core nanobind numpy xarray "dask[distributed]" pytest laspy lazrs sgp4)
if [[ ! -x "$venv/bin/python" ]]; then
  echo "setup: creating the Python environment $venv" >&2
  /usr/bin/python3 -m venv "$venv"
fi
if "$venv/bin/python" -c 'import scikit_build_core, nanobind, numpy, xarray, dask.distributed, pytest, laspy, lazrs, sgp4' 2>/dev/null; then
  echo "setup: Python packages present in $venv" >&2
else
  echo "setup: installing ${python_packages[*]} into $venv" >&2
  "$venv/bin/python" -m pip install -q --disable-pip-version-check "${python_packages[@]}"
fi
