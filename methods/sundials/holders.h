#pragma once
// RAII holders for SUNDIALS' C objects (context, vectors, matrices, linear solvers,
// tables, stepper memories), their constructors with checked results, and views of a
// serial N_Vector as an Eigen vector.
//
// Written against the SUNDIALS 6.4.1 C API (SUNContext_Create(NULL, &ctx)).

#include <Eigen/Core>
#include <cstdio>  // FILE: the SUNDIALS headers below use it without including it
#include <memory>
#include <type_traits>

#include <arkode/arkode_butcher.h>
#include <arkode/arkode_mristep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include "core/ode_system.h"

namespace quadmr::sunwrap {

// Deleters for the two shapes of SUNDIALS free functions: Free(p) and Free(&p).
template <auto Free>
struct FreeValue {
  template <class P>
  void operator()(P p) const {
    Free(p);
  }
};
template <auto Free>
struct FreeAddress {
  template <class P>
  void operator()(P p) const {
    Free(&p);
  }
};
template <class Handle, class Deleter>
using Holder = std::unique_ptr<std::remove_pointer_t<Handle>, Deleter>;

using ContextPtr = Holder<SUNContext, FreeAddress<SUNContext_Free>>;
using VectorPtr = Holder<N_Vector, FreeValue<N_VDestroy>>;
using MatrixPtr = Holder<SUNMatrix, FreeValue<SUNMatDestroy>>;
using LinearSolverPtr = Holder<SUNLinearSolver, FreeValue<SUNLinSolFree>>;
using ButcherTablePtr = Holder<ARKodeButcherTable, FreeValue<ARKodeButcherTable_Free>>;
using CouplingPtr = Holder<MRIStepCoupling, FreeValue<MRIStepCoupling_Free>>;
using InnerStepperPtr = Holder<MRIStepInnerStepper, FreeAddress<MRIStepInnerStepper_Free>>;
// Stepper memories are void*; each module has its own Free(void**).
void FreeErkStep(void* mem);
void FreeArkStep(void* mem);
void FreeMriStep(void* mem);
void FreeCvode(void* mem);
using ArkStepPtr = std::unique_ptr<void, FreeValue<FreeArkStep>>;
using MriStepPtr = std::unique_ptr<void, FreeValue<FreeMriStep>>;
using CvodePtr = std::unique_ptr<void, FreeValue<FreeCvode>>;

ContextPtr MakeContext();
VectorPtr MakeVector(int n, SUNContext ctx);

// Views of a serial N_Vector as an Eigen vector (fixed-size for N, sized by the
// vector's length for kDynamic).
template <int N>
Eigen::Map<Vector<N>> AsEigen(N_Vector v) {
  return Eigen::Map<Vector<N>>(N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v)));
}

}  // namespace quadmr::sunwrap
