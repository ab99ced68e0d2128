// `quadmr study NAME --help` lists the study's settings from the catalog (issue 36): every
// key a study takes has a line saying what it means (control: a pointer to its header).

#include <gtest/gtest.h>

#include <string>

#include "studies/settings_help.h"
#include "studies/study.h"
#include "test_util.h"

namespace quadmr {
namespace {

TEST(StudySettingsHelp, EveryKeyOfEveryStudyHasADescription) {
  for (const auto& study : StudyCatalog()) {
    const auto lines = StudySettingsDescriptions(study.name);
    ASSERT_EQ(lines.size(), study.settings.size()) << study.name;
    for (size_t i = 0; i < lines.size(); ++i) {
      EXPECT_EQ(lines[i].first, study.settings[i]) << study.name;
      EXPECT_NE(lines[i].second, "(no description)") << study.name << "." << lines[i].first;
    }
  }
  EXPECT_TRUE(StudySettingsDescriptions("no-such-study").empty());
}

TEST(StudySettingsHelp, TheCliPrintsTheNamedStudysSettings) {
  const auto r = testing::RunCli("study work-precision --help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Settings [work-precision]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mri_partitions"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("a model without them: its default scenario"), std::string::npos);
  const auto eigen = testing::RunCli("study eigen --help");
  EXPECT_NE(eigen.output.find("times"), std::string::npos) << eigen.output;
  EXPECT_EQ(eigen.output.find("mri_partitions"), std::string::npos) << eigen.output;
}

}  // namespace
}  // namespace quadmr
