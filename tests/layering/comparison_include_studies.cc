// Deliberately wrong: the comparison rule reaches up into the studies that use it
// (issue 35: comparison/ is a layer below studies/, no arrow back).  Must not compile.
#include "comparison/sweep.h"
#include "studies/study.h"
