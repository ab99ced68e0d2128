#pragma once
// Entry points of the studies (one file each in studies/).
#include "studies/study.h"

namespace quadmr {
void RunEigenStudy(StudyContext& ctx);
void RunTable2Study(StudyContext& ctx);
void RunWorstVariableStudy(StudyContext& ctx);
void RunSpeedupStudy(StudyContext& ctx);
void RunWorkPrecisionStudy(StudyContext& ctx);
void RunStabilityStudy(StudyContext& ctx);
void RunControlStudy(StudyContext& ctx);
}  // namespace quadmr
