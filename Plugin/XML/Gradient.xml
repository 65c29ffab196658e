<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="LabelGradientFilter" class="LabelGradientFilter" label="LabelGradientFilter">
      <Documentation
        short_help="Cell-boundary strength and cell corners of a segmented tissue image."
        long_help="From a segmented (label) image of a tissue, computes how strongly each voxel lies on a cell boundary (the image attachment field of Cerutti and Godin 2015, section 4.2.1) and the points where four cells meet (cell corners).">
        Output 1 (Pseudo-gradient) is an image on the same grid as the input. LabelGradient is,
        for each voxel, the number of different cells inside a small ball around it (the
        outside of the tissue counts as one cell, and the number is doubled when the ball
        touches the outside), smoothed by a Gaussian of the same size. Before smoothing it is 1
        inside a cell, 2 outside the tissue and on a wall between two cells, 4 on the tissue
        surface, and higher where walls meet. LabelGradientVector is its gradient, per unit of
        length of the image spacing (e.g. per micrometre). A mesh optimiser uses both to pull
        vertices onto cell walls. Its field data CellVolumeLabels and CellVolumes give every
        cell's volume in the image (voxel count times voxel volume), which EnergyMeshOptimizer
        holds the mesh cells to.
        Output 2 (Image corners) holds one point per cell corner: the average centre of the
        2x2x2 voxel blocks that contain exactly 4 different labels (the outside counted as one,
        written as BackgroundLabel), moved (RefineCorners) to where the walls between the 4 cells
        meet. CornerLabels lists the 4 labels, in ascending order; WindowCount how many blocks
        were averaged. Blocks with 5 or more labels (corners closer
        than one voxel) refine the corners of their 4-label subsets that are found elsewhere and
        create no corner of their own.
        Output 3 (Junction lines) holds the lines where exactly 3 cells meet (the outside counted
        as one), running from corner to corner, as the mesher can protect them: smoothed out of
        the voxel staircase and simplified to a few straight pieces. The image is read as if
        surrounded by one voxel of outside, so the walls that reach the image border end there in
        lines with the outside; the image box's edges inside a cell are given too (box creases).
        Its vertices are the corner nodes (blocks of 2x2x2 voxels with 4 or more labels, merged
        when they touch). Cell arrays: JunctionLabels (the 3 labels of a line, ascending; for a
        corner its 3 lowest), JunctionKind (0 junction line, 1 box crease, 2 corner), LabelCount,
        OnImageBox, Closed (a line that closes on itself, with no corner), Deviation (the line's
        largest distance from its voxel staircase, in voxels). Lines that come closer than 0.05
        voxel anywhere but at their ends are listed in the field array JunctionViolations, with
        a warning.
        A single-label image gives a constant field and no corner (with a warning). The label
        image must be 3-D (at least 2 voxels along each axis) with integer labels.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="point" number_of_components="1" />
        <Documentation>
          The segmented tissue: a 3-D image whose voxels hold integer cell labels.
        </Documentation>
      </InputProperty>

      <StringVectorProperty name="SelectInputScalars" command="SetInputArrayToProcess"
        label="Scalars" number_of_elements="5" element_types="0 0 0 0 2" animateable="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          The point array holding the cell labels (integers; by default the image's scalars).
        </Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty name="Radius" command="SetRadius" label="Radius"
        number_of_elements="1" default_values="1.5">
        <DoubleRangeDomain name="range" min="0" max="50" />
        <Documentation>
          Radius of the ball in which cell labels are counted, and standard deviation of the
          Gaussian smoothing, in voxels of the smallest voxel size (with voxels of 0.2 x 0.2 x
          0.4 um, 1.5 means 0.3 um in every direction). Larger values give a wider, smoother
          boundary field. Must be greater than 0 and at most 50.
        </Documentation>
      </DoubleVectorProperty>

      <IdTypeVectorProperty name="BackgroundLabel" command="SetBackgroundLabel"
        label="BackgroundLabel" number_of_elements="1" default_values="1">
        <Documentation>
          Label of the outside of the tissue (1 in MARS segmentations). Label 0 is outside too.
        </Documentation>
      </IdTypeVectorProperty>

      <IntVectorProperty name="RefineCorners" command="SetRefineCorners" label="RefineCorners"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Place each cell corner where the walls between its 4 cells meet (planes fitted to the
          voxel faces within 4 voxels), instead of the average centre of its 2x2x2 voxel blocks.
          On synthetic tissues with known corners this is 0.17 voxel from the true corner on
          average, against 0.5 voxel for the block average. Off gives the block average.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ComputeGradientVectors" command="SetComputeGradientVectors"
        label="ComputeGradientVectors" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Also compute LabelGradientVector, the direction in which the field rises, as arrows
          one can show. It takes 12 bytes per voxel (0.75 GB for a 63-million-voxel image). The
          mesh optimiser reads only the field (LabelGradient): turn this off to save the memory
          and time when the arrows are not looked at.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ComputeJunctionLines" command="SetComputeJunctionLines"
        label="ComputeJunctionLines" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Compute output 3 (Junction lines). It takes about 15% of the filter's time on a large
          image; off leaves output 3 empty.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="JunctionSmoothing" command="SetJunctionSmoothing"
        label="JunctionSmoothing" number_of_elements="1" default_values="2">
        <IntRangeDomain name="range" min="0" max="20" />
        <Documentation>
          How much the junction lines (output 3) are smoothed out of the voxel staircase: each
          point is averaged with this many neighbours on each side along the line (twice), the
          end corners staying fixed. 0 keeps the staircase. With 2, lines lie about half a voxel
          from their staircase on average.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="JunctionTolerance" command="SetJunctionTolerance"
        label="JunctionTolerance" number_of_elements="1" default_values="0.5">
        <DoubleRangeDomain name="range" min="0" max="10" />
        <Documentation>
          How far (in voxels of the smallest voxel size) a simplified junction line may stray
          from the smoothed one: a line is straight where it is straight within this distance,
          and keeps only the vertices needed elsewhere (about 3.5 per line on a meristem with
          0.5). 0 keeps one vertex per voxel block.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="JunctionMergeDistance" command="SetJunctionMergeDistance"
        label="JunctionMergeDistance" number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" max="10" />
        <Documentation>
          Corners joined by a junction line and closer than this distance (in voxels of the
          smallest voxel size) become one corner, and the short line between them is dropped.
          Very short lines force a mesher to use tiny triangles there. 0 (the default) merges
          nothing; corners whose blocks touch are always one corner.
        </Documentation>
      </DoubleVectorProperty>

      <OutputPort name="Pseudo-gradient" index="0" />
      <OutputPort name="Image corners" index="1" />
      <OutputPort name="Junction lines" index="2" />
      <Hints>
        <ShowInMenu category="TissueMesh" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
