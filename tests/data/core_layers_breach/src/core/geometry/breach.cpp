// A geometry file that includes the detector: the breach core_layers.py must report.
#include "frustum3d/core/detector/detector.hpp"
