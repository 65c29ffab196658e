<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="TissueQualityMetrics" class="TissueQualityMetrics" label="TissueQualityMetrics">
      <Documentation
        short_help="Scores a tissue mesh on the seven quality criteria of Cerutti and Godin (2015)."
        long_help="Scores a cell tissue mesh on the seven quality criteria of the paper Meshing Meristems (Cerutti and Godin, 2015), each from 0 (bad) to 1 (best).">
        Scores a cell tissue mesh (one triangle surface shared by all cells, with the CellLabels
        array saying which two cells each triangle separates) on the seven criteria of Meshing
        Meristems (Cerutti and Godin 2015): Region consistency (cell volumes in the mesh against
        the label image), Interest point preservation (distance, in voxels, from each image cell
        corner to the nearest mesh corner), Cell convexity (cell volume over the volume of the
        convex hull of its vertices), Surface arrangement (angles of three cells meeting on the
        tissue surface, ideally 120 degrees; where the image border cuts the tissue, less
        than 3 voxels from it, corners are left out), Triangle quality (how close triangles are to
        equilateral), Size homogeneity (spread of the triangle areas) and Mesh lightness
        (about 152 triangles per cell or fewer). Output 'Criteria' is a table with one row per
        criterion: Value (0 to 1, 1 best), Target (acceptability threshold), Computed (0 when
        an input it needs is missing; Value is then NaN), Count (cells, triangles or corners
        averaged) and Note (what was left out, or why it was not computed); rows 8 to 12 are
        the variants of the authors' code (Dice overlap, 1 - 2 x eccentricity, 1 - std/mean/sqrt2),
        the same-labels corner distance and the fraction of image cells that the mesh has.
        The column ImageReference gives the value the label image itself reaches, where one
        can be defined: the convexity of the voxel cells, the surface arrangement of the
        image's own corner graph, and 1 for the volume and corner rows; the spider chart draws
        it as a dashed polygon, so that one sees what is attainable. Surface arrangement counts
        spurious corners (one of the three cells reaches the corner only through walls, with
        an angle of 0): their number is in its Note.
        Output 'Cells' is a table with one row per cell: Label, MeshVolume, ImageVolume,
        HullVolume (physical units, cubed), Convexity, Triangles, Neighbors, SurfaceArea,
        ExteriorArea, OnSurface, Closed, InImage, Dice, VoxelConvexity and OnImageBox. Cells
        whose surface is not closed are reported (Closed = 0) and left out of the volume
        criteria. Output 'Mesh' is the scored mesh with the point arrays SurfaceCorner (1 a
        counted surface corner, 2 a spurious one, 3 one on the image box, left out) and
        SpuriousCorner (1 at the spurious corners), to see where they are. Show the Criteria output
        in a Python View with the TissueMesh spider chart script to see the paper's spider chart.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection" port_index="0" label="Input">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <Documentation>
          The tissue mesh to score: triangles with the cell array CellLabels (two labels per
          triangle), as CellComplexMesher or EnergyMeshOptimizer produce it.
        </Documentation>
      </InputProperty>

      <InputProperty name="Image" command="SetInputConnection" port_index="1" label="Image">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <InputArrayDomain name="image_array" attribute_type="point" number_of_components="1"/>
        <Documentation>
          Optional: the segmented label image the mesh was made from. Needed for Region
          consistency (cell volumes are voxel counts times the voxel volume) and to express
          corner distances in voxels of its smallest spacing.
        </Documentation>
        <Hints>
          <Optional/>
        </Hints>
      </InputProperty>

      <InputProperty name="Corners" command="SetInputConnection" port_index="2" label="Corners">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPointSet"/>
        </DataTypeDomain>
        <Documentation>
          Optional: the cell corners found in the image (points where four cells, or three cells
          and the outside, meet), for example the second output of LabelGradientFilter. Needed
          for Interest point preservation.
        </Documentation>
        <Hints>
          <Optional/>
        </Hints>
      </InputProperty>

      <StringVectorProperty name="SelectInputScalars" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2" label="Scalars">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="image_array">
          <RequiredProperties>
            <Property name="Image" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          The label array of the image (integer cell ids), by default its active scalars.
        </Documentation>
      </StringVectorProperty>

      <IdTypeVectorProperty name="BackgroundLabel" command="SetBackgroundLabel" number_of_elements="1"
        default_values="1" label="BackgroundLabel">
        <Documentation>
          Label of the outside of the tissue in the mesh, the image and the corners (label 0 is
          outside too). Default 1, the MARS convention.
        </Documentation>
      </IdTypeVectorProperty>

      <DoubleVectorProperty name="TargetValue" command="SetTargetValue" number_of_elements="1"
        default_values="0.8" label="TargetValue">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>
          Acceptability threshold written as the Target of every criterion (the green band of
          the spider chart runs from it to 1). The paper draws such bands but prints no number;
          0.8 by default.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="ComputeDice" command="SetComputeDice" number_of_elements="1"
        default_values="1" label="ComputeDice">
        <BooleanDomain name="bool"/>
        <Documentation>
          Also compute the Dice overlap between each mesh cell and its voxels (the authors' code
          variant of Region consistency); it voxelises every cell.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ComputeImageReference" command="SetComputeImageReference"
        number_of_elements="1" default_values="1" label="ComputeImageReference">
        <BooleanDomain name="bool"/>
        <Documentation>
          Also compute what the label image itself reaches (the ImageReference column, the
          dashed polygon of the spider chart): the convexity of the voxel cells and the angles
          of the image's own corner graph on the tissue surface. It needs the Image input and
          takes about as long as the other criteria together on a large image.
        </Documentation>
      </IntVectorProperty>

      <OutputPort name="Criteria" index="0">
        <Documentation>One row per quality criterion: Criterion, Value, Target, Computed, Count, Note, ImageReference.</Documentation>
      </OutputPort>
      <OutputPort name="Cells" index="1">
        <Documentation>One row per cell: volumes, hull, convexity, triangles, neighbours, areas.</Documentation>
      </OutputPort>
      <OutputPort name="Mesh" index="2">
        <Documentation>The scored mesh, with the point arrays SurfaceCorner and SpuriousCorner that mark the surface corners.</Documentation>
      </OutputPort>

      <Hints>
        <ShowInMenu category="TissueMesh"/>
        <View type="SpreadSheetView"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
