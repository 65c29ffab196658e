#!/usr/bin/env bash
# Installs every Debian 12 package TissueMesh needs to build, test and run. Non-interactive;
# does nothing when all are present. Run as root (or with sudo available).
set -euo pipefail

packages=(
  # Compilers and build tools.
  build-essential cmake ninja-build pkg-config git
  # ParaView 5.11 with its own VTK, and the -dev packages find_package(ParaView) needs.
  paraview paraview-dev python3-paraview
  qtbase5-dev qttools5-dev libqt5svg5-dev libqt5opengl5-dev libqt5x11extras5-dev qtmultimedia5-dev
  libqt5xmlpatterns5-dev qtxmlpatterns5-dev-tools mpi-default-dev python3-dev python3-mpi4py
  # The MPI launcher (mpiexec) for the data-parallel test under pvbatch.
  mpi-default-bin
  libhdf5-dev libnetcdf-dev libtheora-dev libogg-dev libtiff-dev libpng-dev libjpeg-dev
  zlib1g-dev liblzma-dev liblz4-dev libglew-dev libgl2ps-dev libfreetype-dev libexpat1-dev
  libboost-dev libdouble-conversion-dev libutfcpp-dev libx11-dev libxt-dev libgl-dev
  libxml2-dev libavformat-dev libavcodec-dev libavutil-dev libswscale-dev libgdal-dev
  # Meshing and linear algebra; TBB for parallel meshing.
  libcgal-dev libeigen3-dev libtbb-dev
  # Tests: GoogleTest, libFuzzer (clang), a virtual display for the GUI test, plotting.
  libgtest-dev clang libclang-rt-14-dev xvfb xauth python3-numpy python3-matplotlib
  # HDF5 label images written by the tests (PlantSeg's format); the mesh exports (meshio, which
  # needs h5py for XDMF) and gmsh's Python API that reads them back in the tests.
  python3-h5py python3-meshio python3-gmsh
  # The MPI launcher (mpiexec) for series spread over pvbatch's ranks.
  mpi-default-bin
  # Looking at the GUI as a user sees it (screenshots of the whole window).
  xdotool imagemagick
)

missing=()
for p in "${packages[@]}"; do
  if [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" != "install ok installed" ]; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-dependencies: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-dependencies: installing ${#missing[@]} packages: ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
