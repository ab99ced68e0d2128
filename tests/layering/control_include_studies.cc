// Deliberately wrong: the control application reaches up into the study that runs it
// (issue 35: control/ is a layer below studies/, no arrow back).  Must not compile.
#include "control/experiment.h"
#include "studies/study.h"
