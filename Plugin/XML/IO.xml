<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="INRImageReader" class="INRImageReader" label="INRImageReader">
      <Documentation
        short_help="Reads an INRimage label image (.inr, .inr.gz)."
        long_help="Reads a segmented image in the INRimage format of the MARS and timagetk tools.">
        Reads a 3-D image saved in the INRimage format (.inr, or gzip-compressed .inr.gz), the
        format of the MARS and timagetk segmentation tools. Each voxel holds the label (cell id)
        of the cell it belongs to; the image comes out with one point array "ImageScalars" and
        the voxel size of the file (VX, VY, VZ, usually micrometres) as spacing.
      </Documentation>
      <StringVectorProperty name="FileName" label="FileName" command="SetFileName"
        animateable="0" number_of_elements="1" panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The INR file to read (.inr or .inr.gz).</Documentation>
      </StringVectorProperty>
      <Hints>
        <ReaderFactory extensions="inr inr.gz"
          file_description="INRImage label image (MARS, timagetk)" />
      </Hints>
    </SourceProxy>

    <SourceProxy name="HDF5LabelImageReader" class="HDF5LabelImageReader"
      label="HDF5LabelImageReader">
      <Documentation
        short_help="Reads a label image from an HDF5 file (.h5, .hdf5), as PlantSeg writes."
        long_help="Reads a segmented 3-D image stored in an HDF5 file, the format of PlantSeg.">
        Reads a segmented 3-D image from an HDF5 file (.h5 or .hdf5), the format PlantSeg and
        many other segmentation tools write. Each voxel holds the label (cell id) of the cell it
        belongs to. The dataset is stored z, y, x; the image comes out with the axes in x, y, z
        order, one point array named after the dataset, and the voxel size from the file's
        element_size_um attribute (given in z, y, x order, usually micrometres) as spacing; 1
        when the file has none.
      </Documentation>
      <StringVectorProperty name="FileName" label="FileName" command="SetFileName"
        animateable="0" number_of_elements="1" panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The HDF5 file to read (.h5 or .hdf5).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="DatasetNames" information_only="1"
        command="GetDatasetNames">
        <StringArrayHelper />
        <Documentation>The 3-D integer datasets of the file.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="DatasetName" label="DatasetName" command="SetDatasetName"
        number_of_elements="1" default_values="">
        <StringListDomain name="list">
          <RequiredProperties>
            <Property name="DatasetNames" function="StringInfo" />
          </RequiredProperties>
        </StringListDomain>
        <Documentation>
          The dataset that holds the labels, by its path inside the file (for instance
          segmentation, label or /volumes/labels). Empty (the default) takes the first 3-D
          integer dataset whose name contains "label", "seg" or "cell". Raw microscope images
          and probability maps are not label images.
        </Documentation>
      </StringVectorProperty>
      <Hints>
        <ReaderFactory extensions="h5 hdf5"
          file_description="HDF5 label image (PlantSeg)" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>

  <ProxyGroup name="writers">
    <WriterProxy name="INRImageWriter" class="INRImageWriter" label="INRImageWriter"
      supports_parallel="0">
      <Documentation
        short_help="Writes an image as an INRimage file (.inr, .inr.gz)."
        long_help="Writes a label image in the INRimage format of the MARS and timagetk tools.">
        Writes an image (for instance a label image) in the INRimage format read by the MARS and
        timagetk tools: the active point scalars, one value per voxel, with the spacing as voxel
        size. A name ending in .gz is gzip-compressed. The origin is not stored by the format.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection" panel_visibility="never">
        <DataTypeDomain name="input_type" composite_data_supported="0">
          <DataType value="vtkImageData" />
        </DataTypeDomain>
        <Documentation>The image to write.</Documentation>
      </InputProperty>
      <StringVectorProperty name="FileName" label="FileName" command="SetFileName"
        number_of_elements="1" panel_visibility="never">
        <Documentation>The file to write; a name ending in .gz is compressed.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="ByteOrder" label="ByteOrder" command="SetByteOrder"
        number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="BigEndian" />
          <Entry value="1" text="LittleEndian" />
        </EnumerationDomain>
        <Documentation>
          Byte order of the voxel values in the file: LittleEndian (CPU=decm, what MARS and
          timagetk write on PCs) or BigEndian (CPU=sun). Both read back the same.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="CompressionLevel" label="CompressionLevel"
        command="SetCompressionLevel" number_of_elements="1" default_values="6">
        <IntRangeDomain name="range" min="1" max="9" />
        <Documentation>
          gzip compression level for .inr.gz files: 1 is fastest, 9 gives the smallest file.
        </Documentation>
      </IntVectorProperty>
      <Hints>
        <!-- ParaView's writer factory matches the last extension only: "gz" lets it pick this
             writer for "name.inr.gz" (the file is compressed because the name ends in .gz). -->
        <WriterFactory extensions="inr inr.gz gz"
          file_description="INRImage label image (MARS, timagetk)" />
      </Hints>
    </WriterProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
