// fixture for test_architecture_layers_catches_violation: a controller file that
// includes a simulator header (never compiled)
#include "sim/sim_loop.h"
