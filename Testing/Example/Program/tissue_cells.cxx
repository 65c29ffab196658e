// SPDX-License-Identifier: BSD-3-Clause
// Reads a segmented tissue image (.inr/.inr.gz), meshes every cell with TissueMesh and prints
// what it found. Usage: tissue_cells IMAGE.inr.gz
#include "CellComplexMesher.h"
#include "INRImageReader.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPolyData.h"

#include <iostream>

int main(int argc, char* argv[])
{
  if (argc != 2)
  {
    std::cerr << "usage: " << argv[0] << " IMAGE.inr.gz\n";
    return 2;
  }
  vtkNew<INRImageReader> reader;
  reader->SetFileName(argv[1]);
  vtkNew<CellComplexMesher> mesher;
  mesher->SetInputConnection(reader->GetOutputPort());
  mesher->Update();

  vtkImageData* image = reader->GetOutput();
  vtkPolyData* mesh = mesher->GetOutput(0);
  vtkDataArray* labels = mesh->GetFieldData()->GetArray("Labels");
  vtkDataArray* missing = mesh->GetFieldData()->GetArray("MissingLabels");
  if (image->GetNumberOfPoints() == 0 || mesh->GetNumberOfCells() == 0 || !labels)
  {
    std::cerr << "meshing failed\n";
    return 1;
  }
  const vtkIdType nmissing = missing ? missing->GetNumberOfTuples() : 0;
  std::cout << argv[1] << ": " << image->GetNumberOfPoints() << " voxels, "
            << labels->GetNumberOfTuples() << " cells, " << mesh->GetNumberOfPoints()
            << " vertices, " << mesh->GetNumberOfCells() << " triangles\n";
  if (nmissing == 0)
  {
    std::cout << "every cell meshed\n";
    return 0;
  }
  std::cout << nmissing << " cells not meshed\n";
  return 1;
}
