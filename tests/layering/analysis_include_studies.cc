// Deliberately wrong: the linear analysis reaches up into the studies that use it
// (issue 35: analysis/ is a layer below studies/, no arrow back).  Must not compile.
#include "analysis/eigen_analysis.h"
#include "studies/study.h"
