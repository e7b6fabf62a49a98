// Fixture for scripts/check_layers (never compiled): a core file reaching up a layer.
#include "engine/data/trajectory_csv.hpp"
