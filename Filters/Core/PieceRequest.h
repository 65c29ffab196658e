// SPDX-License-Identifier: BSD-3-Clause
// Data-parallel runs (pvbatch or pvserver under mpiexec -n N): how the filters share the work.
//
// A cell complex is one conformal mesh of the whole image (the walls are shared, the volume
// constraint couples every cell, the pseudo-gradient's balls reach across any split), so it is
// never computed in pieces. Piece 0 (rank 0) asks its inputs for the whole image and computes
// everything; every other piece asks for nothing and produces empty outputs, without an error.
// Gathered over the ranks, the result is that of one rank. Readers that do not split images
// (ParaView's, the INR and the HDF5 reader) give the whole image to piece 0 only.
#ifndef PieceRequest_h
#define PieceRequest_h

#include "TissueMeshFiltersModule.h"

class vtkInformation;
class vtkInformationVector;

namespace tissuemesh
{
/// Whether the request on an output's information is for a piece other than 0.
TISSUEMESHFILTERS_EXPORT bool IsSecondaryPiece(vtkInformation* outInfo);
/// The same for any output of an algorithm.
TISSUEMESHFILTERS_EXPORT bool IsSecondaryPiece(vtkInformationVector* outputs);

/// Sets the update extent of an image input: its whole extent for piece 0, an empty extent for
/// other pieces (see IsSecondaryPiece). Does nothing without a whole extent.
TISSUEMESHFILTERS_EXPORT void RequestWholeImageOnFirstPiece(
  vtkInformation* inInfo, bool secondary);
}

#endif
