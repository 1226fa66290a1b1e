// Stub; see bundle_adjuster.h.
#include "odometry/bundle_adjuster.h"
