// Stub; see pose_optimizer.h.
#include "odometry/pose_optimizer.h"
