#include "methods/sundials/holders.h"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>

#include "methods/sundials/flags.h"

namespace quadmr::sunwrap {

void FreeErkStep(void* mem) { ERKStepFree(&mem); }
void FreeArkStep(void* mem) { ARKStepFree(&mem); }
void FreeMriStep(void* mem) { MRIStepFree(&mem); }
void FreeCvode(void* mem) { CVodeFree(&mem); }

ContextPtr MakeContext() {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr)
    throw SundialsError("SUNContext_Create failed");
  return ContextPtr(ctx);
}

VectorPtr MakeVector(int n, SUNContext ctx) {
  VectorPtr v(CheckCreated(N_VNew_Serial(n, ctx), "N_VNew_Serial"));
  N_VConst(0.0, v.get());
  return v;
}

}  // namespace quadmr::sunwrap
