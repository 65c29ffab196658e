// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class INRImageWriter
 * @brief Writes a vtkImageData as an INRimage file (.inr, or gzip-compressed .inr.gz).
 *
 * Writes the active point scalars of the input (or its only point array), which must have one
 * component, of any integer type (8 to 64 bits, signed or not) or float/double. The spacing
 * becomes VX/VY/VZ; the origin is not stored by the format (a warning says so when it is not
 * 0). A file name ending in ".gz" is gzip-compressed. What INRImageReader reads back is the
 * same image, bit for bit.
 */
#ifndef INRImageWriter_h
#define INRImageWriter_h

#include "TissueMeshFiltersModule.h"
#include "vtkWriter.h"

class vtkImageData;

class TISSUEMESHFILTERS_EXPORT INRImageWriter : public vtkWriter
{
public:
  static INRImageWriter* New();
  vtkTypeMacro(INRImageWriter, vtkWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Byte orders of the written voxels (the INR CPU field: decm or sun).
  enum ByteOrders
  {
    BigEndian = 0,
    LittleEndian = 1
  };

  ///@{
  /// The file to write; a name ending in ".gz" is gzip-compressed. Default: none.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// Byte order of the voxels in the file. Default: LittleEndian (CPU=decm, as MARS writes).
  vtkSetClampMacro(ByteOrder, int, BigEndian, LittleEndian);
  vtkGetMacro(ByteOrder, int);
  void SetByteOrderToBigEndian() { this->SetByteOrder(BigEndian); }
  void SetByteOrderToLittleEndian() { this->SetByteOrder(LittleEndian); }
  ///@}

  ///@{
  /// gzip compression level for .gz names, 1 (fastest) to 9 (smallest). Default: 6.
  vtkSetClampMacro(CompressionLevel, int, 1, 9);
  vtkGetMacro(CompressionLevel, int);
  ///@}

  vtkImageData* GetInput();

protected:
  INRImageWriter();
  ~INRImageWriter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  void WriteData() override;

  char* FileName = nullptr;
  int ByteOrder = LittleEndian;
  int CompressionLevel = 6;

private:
  INRImageWriter(const INRImageWriter&) = delete;
  void operator=(const INRImageWriter&) = delete;
};

#endif
