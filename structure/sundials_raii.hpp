#pragma once
/// \file sundials_raii.hpp
/// One owner per SUNDIALS object. Declare the context first so it is destroyed last.

#include <memory>
#include <nvector/nvector_serial.h>
#include <stdexcept>
#include <string>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "sparse_pattern.hpp"

namespace piezoflag::sun {

class Context {
public:
  Context();
  ~Context() { SUNContext_Free(&ctx_); }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  operator SUNContext() const { return ctx_; }

private:
  SUNContext ctx_ = nullptr;
};

struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct SolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
using Vector = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using Matrix = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolver = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter>;

Vector make_vector(sunindextype n, SUNContext ctx);
/// A CSC matrix with exactly the pattern's structure.
Matrix make_csc(const SparsePattern& p, SUNContext ctx);
/// Copy the pattern's current values (and structure) into a CSC SUNMatrix.
void copy_into(const SparsePattern& p, SUNMatrix A);

/// Throw std::runtime_error naming the call if a SUNDIALS constructor returned null.
template <class T> T* not_null(T* p, const char* what) {
  if (!p) throw std::runtime_error(std::string(what) + " failed (out of memory?)");
  return p;
}

} // namespace piezoflag::sun
