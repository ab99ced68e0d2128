#include "methods/sundials/flags.h"

#include <arkode/arkode_arkstep.h>
#include <cstdlib>
#include <cvode/cvode.h>
#include <fmt/format.h>

namespace quadmr::sunwrap {

namespace {
// SUNDIALS' *GetReturnFlagName return a malloc'ed string the caller frees.
std::string TakeName(char* name) {
  if (name == nullptr) return "unknown flag";
  std::string s(name);
  std::free(name);
  return s;
}
}  // namespace

std::string ArkodeFlagName(long flag) { return TakeName(ARKStepGetReturnFlagName(flag)); }
std::string CvodeFlagName(long flag) { return TakeName(CVodeGetReturnFlagName(flag)); }

std::string ArkodeFailure(const char* function, int flag) {
  return fmt::format("{} failed with flag {} ({})", function, flag, ArkodeFlagName(flag));
}
std::string CvodeFailure(const char* function, int flag) {
  return fmt::format("{} failed with flag {} ({})", function, flag, CvodeFlagName(flag));
}

void CheckArkode(int flag, const char* function) {
  if (flag < 0) throw SundialsError(ArkodeFailure(function, flag));
}
void CheckCvode(int flag, const char* function) {
  if (flag < 0) throw SundialsError(CvodeFailure(function, flag));
}

void ErrorLog::Handler(int error_code, const char* module, const char* function, char* msg,
                       void* self) {
  // Warnings (positive codes, e.g. "t + h = t") are not failures; keep errors only.
  if (error_code >= 0) return;
  static_cast<ErrorLog*>(self)->last =
      fmt::format("[{} {}] {}", module ? module : "", function ? function : "", msg ? msg : "");
}

}  // namespace quadmr::sunwrap
