// Placeholder until this study is written; it fails loudly rather than write files.
#include <stdexcept>

#include "studies/studies.h"

namespace quadmr {
void RunControlStudy(StudyContext&) { throw std::runtime_error("study not implemented yet"); }
}  // namespace quadmr
