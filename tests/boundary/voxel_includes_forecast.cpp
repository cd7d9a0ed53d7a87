// Compiled as a file of module voxel (gnssray_compile_as_module): voxel sits below forecast in
// src/modules.cmake, so this include must not be found and the build must fail.
#include "gnssray/forecast/forecast.hpp"

int gnssrayBoundaryCheckUpward() { return 0; }
