#include "sundials_raii.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace piezoflag::sun {

Context::Context() {
  if (SUNContext_Create(nullptr, &ctx_) != 0 || !ctx_)
    throw std::runtime_error("SUNContext_Create failed");
}

Vector make_vector(sunindextype n, SUNContext ctx) {
  return Vector(not_null(N_VNew_Serial(n, ctx), "N_VNew_Serial"));
}

Matrix make_csc(const SparsePattern& p, SUNContext ctx) {
  Matrix A(not_null(SUNSparseMatrix(p.size(), p.size(), p.nnz(), CSC_MAT, ctx), "SUNSparseMatrix"));
  copy_into(p, A.get());
  return A;
}

void copy_into(const SparsePattern& p, SUNMatrix A) {
  if (SUNSparseMatrix_NNZ(A) < p.nnz())
    throw std::logic_error("copy_into: matrix too small for the pattern");
  sunindextype* colptr = SUNSparseMatrix_IndexPointers(A);
  sunindextype* rowind = SUNSparseMatrix_IndexValues(A);
  realtype* data = SUNSparseMatrix_Data(A);
  std::copy(p.colptr().begin(), p.colptr().end(), colptr);
  std::copy(p.rowind().begin(), p.rowind().end(), rowind);
  std::copy(p.values().begin(), p.values().end(), data);
}

} // namespace piezoflag::sun
