#pragma once
// Entry points of the studies (one file each in studies/).
#include "studies/study.h"

namespace quadmr {
// Each study's settings keys ([eigen], [table2], ...): the one list, read by the study
// and checked by the catalog before any work (SPEC 6.5).
const std::vector<std::string>& Table2SettingsKeys();
const std::vector<std::string>& WorstVariableSettingsKeys();
const std::vector<std::string>& SpeedupSettingsKeys();
const std::vector<std::string>& WorkPrecisionSettingsKeys();
const std::vector<std::string>& StabilitySettingsKeys();
const std::vector<std::string>& CrossoverSettingsKeys();
const std::vector<std::string>& ScaleSettingsKeys();
const std::vector<std::string>& FleetSettingsKeys();  // issue 34 (studies/fleet.cc)

void RunEigenStudy(StudyContext& ctx);
void RunTable2Study(StudyContext& ctx);
void RunWorstVariableStudy(StudyContext& ctx);
void RunSpeedupStudy(StudyContext& ctx);
void RunWorkPrecisionStudy(StudyContext& ctx);
void RunStabilityStudy(StudyContext& ctx);
void RunCrossoverStudy(StudyContext& ctx);
void RunControlStudy(StudyContext& ctx);
void RunScaleStudy(StudyContext& ctx);
void RunFleetStudy(StudyContext& ctx);
}  // namespace quadmr
