// SPDX-License-Identifier: BSD-3-Clause
#include "HDF5LabelImage.h"

#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace tissuemesh
{
namespace hdf5
{
namespace
{
// Keeps HDF5 from printing its error stack to stderr while this object lives, and gives the
// innermost message of a failure. The caller's own printing is put back afterwards, so that a
// host process that uses HDF5 (ParaView does) sees no change.
class QuietErrors
{
public:
  QuietErrors()
  {
    H5Eget_auto2(H5E_DEFAULT, &this->Function, &this->Data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, this->Function, this->Data); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

  // The most specific message on HDF5's error stack (empty when there is none), and a clear
  // stack for the next call.
  static std::string Innermost()
  {
    std::string message;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* error, void* data) -> herr_t
      {
        if (n == 0 && error && error->desc)
        {
          *static_cast<std::string*>(data) = error->desc;
        }
        return 0;
      },
      &message);
    H5Eclear2(H5E_DEFAULT);
    return message;
  }

private:
  H5E_auto2_t Function = nullptr;
  void* Data = nullptr;
};

// Closes an HDF5 identifier when it goes out of scope.
class Handle
{
public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer close)
    : Id(id)
    , Close(close)
  {
  }
  ~Handle()
  {
    if (this->Id >= 0)
    {
      this->Close(this->Id);
    }
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t Get() const { return this->Id; }
  bool Valid() const { return this->Id >= 0; }

private:
  hid_t Id;
  Closer Close;
};

std::string WithReason(const std::string& what)
{
  const std::string reason = QuietErrors::Innermost();
  return reason.empty() ? what : what + " (" + reason + ")";
}

hid_t OpenFile(const std::string& name, std::string& error)
{
  if (!std::ifstream(name, std::ios::binary))
  {
    error = "the file does not exist or cannot be read";
    return -1;
  }
  const htri_t isHDF5 = H5Fis_hdf5(name.c_str());
  if (isHDF5 <= 0)
  {
    const std::string reason = QuietErrors::Innermost();
    error = isHDF5 == 0 ? std::string("not an HDF5 file")
                        : "the file cannot be opened" + (reason.empty() ? "" : " (" + reason + ")");
    return -1;
  }
  const hid_t file = H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0)
  {
    error = WithReason("HDF5 cannot open it; the file is damaged or truncated");
  }
  return file;
}

// Fills `dataset` from an open dataset identifier.
void Describe(hid_t id, Dataset& dataset)
{
  Handle space(H5Dget_space(id), H5Sclose);
  if (space.Valid())
  {
    const int rank = H5Sget_simple_extent_ndims(space.Get());
    if (rank > 0)
    {
      std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
      H5Sget_simple_extent_dims(space.Get(), dims.data(), nullptr);
      dataset.Shape.assign(dims.begin(), dims.end());
    }
  }
  Handle type(H5Dget_type(id), H5Tclose);
  if (type.Valid())
  {
    const H5T_class_t typeClass = H5Tget_class(type.Get());
    dataset.BytesPerValue = static_cast<int>(H5Tget_size(type.Get()));
    if (typeClass == H5T_INTEGER)
    {
      dataset.Kind =
        H5Tget_sign(type.Get()) == H5T_SGN_NONE ? ValueKind::Unsigned : ValueKind::Signed;
    }
    else if (typeClass == H5T_FLOAT)
    {
      dataset.Kind = ValueKind::Float;
    }
  }
}

struct VisitState
{
  std::vector<Dataset>* Datasets;
};

#if H5_VERSION_GE(1, 12, 0)
using LinkInfo = H5L_info2_t;
#define TISSUEMESH_H5LVISIT H5Lvisit2
#else
using LinkInfo = H5L_info_t;
#define TISSUEMESH_H5LVISIT H5Lvisit
#endif

herr_t VisitLink(hid_t group, const char* name, const LinkInfo* info, void* data)
{
  if (info->type != H5L_TYPE_HARD)
  {
    return 0; // soft and external links point at datasets listed elsewhere, or outside
  }
  Handle object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
  if (!object.Valid() || H5Iget_type(object.Get()) != H5I_DATASET)
  {
    H5Eclear2(H5E_DEFAULT);
    return 0;
  }
  Dataset dataset;
  dataset.Path = std::string("/") + name;
  Describe(object.Get(), dataset);
  static_cast<VisitState*>(data)->Datasets->push_back(dataset);
  return 0;
}

std::string Lower(std::string text)
{
  std::transform(text.begin(), text.end(), text.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string Normalised(const std::string& path)
{
  return (path.empty() || path[0] != '/') ? "/" + path : path;
}

std::string ShapeText(const std::vector<std::uint64_t>& shape)
{
  std::ostringstream text;
  for (std::size_t i = 0; i < shape.size(); ++i)
  {
    text << (i ? " x " : "") << shape[i];
  }
  return shape.empty() ? std::string("a scalar") : text.str();
}

std::string DatasetList(const std::vector<Dataset>& datasets)
{
  if (datasets.empty())
  {
    return "the file holds no dataset";
  }
  std::ostringstream text;
  text << "its datasets: ";
  for (std::size_t i = 0; i < datasets.size(); ++i)
  {
    text << (i ? ", " : "") << datasets[i].Path << " (" << ShapeText(datasets[i].Shape) << " "
         << datasets[i].TypeName() << ")";
  }
  return text.str();
}

// element_size_um (z, y, x) of the dataset, else of the file's root group: the voxel size.
void ReadSpacing(hid_t file, hid_t dataset, Image& image)
{
  static const char* const name = "element_size_um";
  for (hid_t owner : { dataset, file })
  {
    if (H5Aexists(owner, name) <= 0)
    {
      H5Eclear2(H5E_DEFAULT);
      continue;
    }
    Handle attribute(H5Aopen(owner, name, H5P_DEFAULT), H5Aclose);
    Handle space(H5Aget_space(attribute.Get()), H5Sclose);
    Handle type(H5Aget_type(attribute.Get()), H5Tclose);
    const H5T_class_t typeClass = type.Valid() ? H5Tget_class(type.Get()) : H5T_NO_CLASS;
    double zyx[3] = { 0.0, 0.0, 0.0 };
    const bool numbers = typeClass == H5T_INTEGER || typeClass == H5T_FLOAT;
    if (!space.Valid() || H5Sget_simple_extent_npoints(space.Get()) != 3 || !numbers ||
      H5Aread(attribute.Get(), H5T_NATIVE_DOUBLE, zyx) < 0)
    {
      H5Eclear2(H5E_DEFAULT);
      image.Warnings.push_back("element_size_um is not three numbers; voxel size 1 x 1 x 1 used");
      return;
    }
    for (double v : zyx)
    {
      if (!std::isfinite(v) || v <= 0.0)
      {
        image.Warnings.push_back(
          "element_size_um holds a size that is not positive; voxel size 1 x 1 x 1 used");
        return;
      }
    }
    image.Spacing = { { zyx[2], zyx[1], zyx[0] } };
    image.SpacingFromFile = true;
    return;
  }
}

hid_t NativeType(const Dataset& dataset)
{
  const bool isSigned = dataset.Kind == ValueKind::Signed;
  switch (dataset.BytesPerValue)
  {
    case 1:
      return isSigned ? H5T_NATIVE_INT8 : H5T_NATIVE_UINT8;
    case 2:
      return isSigned ? H5T_NATIVE_INT16 : H5T_NATIVE_UINT16;
    case 4:
      return isSigned ? H5T_NATIVE_INT32 : H5T_NATIVE_UINT32;
    case 8:
      return isSigned ? H5T_NATIVE_INT64 : H5T_NATIVE_UINT64;
    default:
      return -1;
  }
}
} // namespace

bool Dataset::IsLabelImage() const
{
  return this->Shape.size() == 3 &&
    (this->Kind == ValueKind::Unsigned || this->Kind == ValueKind::Signed) &&
    (this->BytesPerValue == 1 || this->BytesPerValue == 2 || this->BytesPerValue == 4 ||
      this->BytesPerValue == 8);
}

bool Dataset::NameSuggestsLabels() const
{
  const std::string base = Lower(this->Path.substr(this->Path.find_last_of('/') + 1));
  for (const char* hint : { "label", "seg", "cell" })
  {
    if (base.find(hint) != std::string::npos)
    {
      return true;
    }
  }
  return false;
}

std::string Dataset::TypeName() const
{
  const std::string bits = std::to_string(8 * this->BytesPerValue);
  switch (this->Kind)
  {
    case ValueKind::Unsigned:
      return "uint" + bits;
    case ValueKind::Signed:
      return "int" + bits;
    case ValueKind::Float:
      return "float" + bits;
    default:
      return "non-numeric";
  }
}

bool IsHDF5File(const std::string& name)
{
  QuietErrors quiet;
  const htri_t result = H5Fis_hdf5(name.c_str());
  QuietErrors::Innermost();
  return result > 0;
}

bool ListDatasets(const std::string& name, std::vector<Dataset>& datasets, std::string& error)
{
  QuietErrors quiet;
  datasets.clear();
  Handle file(OpenFile(name, error), H5Fclose);
  if (!file.Valid())
  {
    return false;
  }
  VisitState state{ &datasets };
  if (TISSUEMESH_H5LVISIT(file.Get(), H5_INDEX_NAME, H5_ITER_INC, VisitLink, &state) < 0)
  {
    error = WithReason("its groups cannot be listed; the file is damaged");
    return false;
  }
  return true;
}

int ChooseLabelDataset(const std::vector<Dataset>& datasets)
{
  for (std::size_t i = 0; i < datasets.size(); ++i)
  {
    if (datasets[i].IsLabelImage() && datasets[i].NameSuggestsLabels())
    {
      return static_cast<int>(i);
    }
  }
  return -1;
}

int FindDataset(const std::vector<Dataset>& datasets, const std::string& path)
{
  const std::string wanted = Normalised(path);
  for (std::size_t i = 0; i < datasets.size(); ++i)
  {
    if (datasets[i].Path == wanted)
    {
      return static_cast<int>(i);
    }
  }
  return -1;
}

bool DescribeImage(const std::string& name, const std::string& path, Image& image,
  std::string& error)
{
  image = Image();
  std::vector<Dataset> datasets;
  if (!ListDatasets(name, datasets, error))
  {
    return false;
  }
  int index = -1;
  if (path.empty())
  {
    index = ChooseLabelDataset(datasets);
    if (index < 0)
    {
      error = "no 3-D integer dataset with a name that suggests labels (label, seg, cell); "
              "name it (DatasetName in ParaView, --dataset in the command); " +
        DatasetList(datasets);
      return false;
    }
  }
  else
  {
    index = FindDataset(datasets, path);
    if (index < 0)
    {
      error = "no dataset " + Normalised(path) + "; " + DatasetList(datasets);
      return false;
    }
  }
  const Dataset& dataset = datasets[static_cast<std::size_t>(index)];
  if (dataset.Shape.size() != 3)
  {
    error = "dataset " + dataset.Path + " is " + ShapeText(dataset.Shape) +
      ", not a 3-D image (z, y, x)";
    return false;
  }
  if (dataset.Kind == ValueKind::Float)
  {
    error = "dataset " + dataset.Path + " holds " + dataset.TypeName() +
      " values, not integer labels (a probability or raw image, not a segmentation)";
    return false;
  }
  if (!dataset.IsLabelImage())
  {
    error = "dataset " + dataset.Path + " holds " + dataset.TypeName() +
      " values, not integer labels";
    return false;
  }
  for (std::uint64_t n : dataset.Shape)
  {
    if (n == 0 || n > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
    {
      error = "dataset " + dataset.Path + " has " + ShapeText(dataset.Shape) +
        " values, which VTK cannot hold as an image";
      return false;
    }
  }
  image.Source = dataset;
  image.Dimensions = { { static_cast<std::int64_t>(dataset.Shape[2]),
    static_cast<std::int64_t>(dataset.Shape[1]), static_cast<std::int64_t>(dataset.Shape[0]) } };

  QuietErrors quiet;
  Handle file(H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  Handle data(file.Valid() ? H5Dopen2(file.Get(), dataset.Path.c_str(), H5P_DEFAULT) : -1,
    H5Dclose);
  if (!data.Valid())
  {
    error = WithReason("dataset " + dataset.Path + " cannot be opened");
    return false;
  }
  ReadSpacing(file.Get(), data.Get(), image);
  return true;
}

bool ReadValues(
  const std::string& name, const Image& image, const Allocator& allocate, std::string& error)
{
  const Dataset& dataset = image.Source;
  std::uint64_t count = 1;
  for (std::int64_t n : image.Dimensions)
  {
    count *= static_cast<std::uint64_t>(n);
  }
  const std::uint64_t bytes = count * static_cast<std::uint64_t>(dataset.BytesPerValue);
  QuietErrors quiet;
  Handle file(H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  Handle data(file.Valid() ? H5Dopen2(file.Get(), dataset.Path.c_str(), H5P_DEFAULT) : -1,
    H5Dclose);
  if (!data.Valid())
  {
    error = WithReason("dataset " + dataset.Path + " cannot be opened");
    return false;
  }
  void* memory = allocate(bytes);
  if (!memory)
  {
    error = "not enough memory for " + std::to_string(bytes) + " bytes of labels";
    return false;
  }
  if (H5Dread(data.Get(), NativeType(dataset), H5S_ALL, H5S_ALL, H5P_DEFAULT, memory) < 0)
  {
    error = WithReason("the values of " + dataset.Path +
      " cannot be read; the file is damaged or truncated");
    return false;
  }
  return true;
}
} // namespace hdf5
} // namespace tissuemesh
