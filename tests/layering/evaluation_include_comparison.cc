// Deliberately wrong: the metrics and timing reach up into the comparison rule built
// on them (issue 35: comparison/ sits above evaluation/).  Must not compile.
#include "evaluation/timing.h"
#include "comparison/equal_accuracy.h"
