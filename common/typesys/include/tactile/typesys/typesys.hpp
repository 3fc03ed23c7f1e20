#pragma once
// tactile::typesys: runtime descriptions of the project's message types (from the embedded IDL), dynamic
// CDR decoding and encoding, text (YAML, JSON) and ros2msg schemas. No DDS.
#include "tactile/typesys/cdr.hpp"
#include "tactile/typesys/names.hpp"
#include "tactile/typesys/print.hpp"
#include "tactile/typesys/registry.hpp"
#include "tactile/typesys/schema.hpp"
#include "tactile/typesys/types.hpp"
#include "tactile/typesys/value.hpp"
