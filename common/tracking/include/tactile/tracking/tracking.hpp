#pragma once
// tactile::tracking: camera frames -> markers -> displacement fields, and their pictures.
#include "tactile/tracking/detector.hpp"
#include "tactile/tracking/grid.hpp"
#include "tactile/tracking/interpolate.hpp"
#include "tactile/tracking/pipeline.hpp"
#include "tactile/tracking/tracker.hpp"
#include "tactile/tracking/visualize.hpp"
