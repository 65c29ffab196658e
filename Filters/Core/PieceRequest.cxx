// SPDX-License-Identifier: BSD-3-Clause
#include "PieceRequest.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkStreamingDemandDrivenPipeline.h"

namespace tissuemesh
{
bool IsSecondaryPiece(vtkInformation* outInfo)
{
  return outInfo != nullptr &&
    outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) &&
    outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) > 0;
}

bool IsSecondaryPiece(vtkInformationVector* outputs)
{
  const int n = outputs != nullptr ? outputs->GetNumberOfInformationObjects() : 0;
  for (int i = 0; i < n; ++i)
  {
    if (IsSecondaryPiece(outputs->GetInformationObject(i)))
    {
      return true;
    }
  }
  return false;
}

void RequestWholeImageOnFirstPiece(vtkInformation* inInfo, bool secondary)
{
  if (inInfo == nullptr || !inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    return;
  }
  static const int empty[6] = { 0, -1, 0, -1, 0, -1 };
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
    secondary ? empty : inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()), 6);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT(), 1);
}
}
