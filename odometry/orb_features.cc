// Stub; see orb_features.h.
#include "odometry/orb_features.h"
