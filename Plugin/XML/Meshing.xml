<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="CellComplexMesher" class="CellComplexMesher" label="CellComplexMesher">
      <Documentation
        short_help="Light conformal triangle mesh of every cell of a segmented tissue image."
        long_help="From a segmented (label) image of a tissue, builds one triangle mesh of all cells, with the vertices shared where cells meet, by Delaunay refinement with CGAL Mesh_3 (Cerutti and Godin 2015, section 3.2).">
        The image is filled with tetrahedra that follow the cell boundaries (CGAL Mesh_3); the
        triangles between tetrahedra of different cells (the outside of the tissue counted as
        one more cell) form the tissue mesh. Every cell with at least MinimumCellVoxels voxels is
        seeded on each of its walls, checked (its surface must be closed and oriented outward)
        and seeded again until it is; a cell that still cannot be meshed, and every cell below
        the minimum, is named in a warning and in the field array MissingLabels, never dropped
        silently.
        Output 1 (Tissue mesh): triangles with CellLabels (the two cells on either side; the
        triangle's normal points from the first to the second; the outside is written as
        BackgroundLabel), CellCount per vertex (how many cells, outside included, touch it: 4 or
        more at cell corners), and the field arrays Labels (every cell of the image) and
        MissingLabels.
        Output 2 (Tetrahedra): the tetrahedra of the cells, with their cell Label.
        Sizes and distances are in voxels of the smallest voxel size; the mesh is in the
        image's physical coordinates (origin and voxel size honoured).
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
          The segmented tissue: a 3-D image whose voxels hold integer cell labels (8 to 64 bits).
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

      <DoubleVectorProperty name="FacetDistance" command="SetFacetDistance" label="FacetDistance"
        number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" max="10000" />
        <Documentation>
          How far a triangle may lie from the cell wall it approximates, in voxels of the
          smallest voxel size: 0 or from 0.05 to 10,000. 0 (default) chooses it from the cells:
          the cube root of the mean cell volume divided by 3 pi (the paper's value, about 2.7
          voxels for cells of 26,000 voxels). Smaller values follow the walls more closely with
          many more triangles. On the
          outer surface of the tissue half this distance is used (it is curved, and coarse
          triangles would cut volume off the surface cells).
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="FacetSize" command="SetFacetSize" label="FacetSize"
        number_of_elements="1" default_values="9">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Largest triangle size: the radius of the sphere through a triangle's corners centred on
          the wall, in voxels of the smallest voxel size (0 = no limit).
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="FacetAngle" command="SetFacetAngle" label="FacetAngle"
        number_of_elements="1" default_values="20">
        <DoubleRangeDomain name="range" min="0" max="35" />
        <Documentation>
          Smallest angle of the triangles, in degrees (at most 35; the refinement is only
          guaranteed to end up to 30). At 30 the mesh around the protected junction lines
          becomes about 1.6 times finer for little better triangles.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="CellRadiusEdgeRatio" command="SetCellRadiusEdgeRatio"
        label="CellRadiusEdgeRatio" number_of_elements="1" default_values="4">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Largest ratio between the radius of a tetrahedron's circumscribed sphere and its
          shortest edge (shape of the tetrahedra; 0 = no limit, otherwise at least 2).
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="TetrahedronSize" command="SetTetrahedronSize" label="TetrahedronSize"
        number_of_elements="1" default_values="60">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Largest radius of a tetrahedron's circumscribed sphere, in voxels of the smallest voxel
          size (0 = no limit).
        </Documentation>
      </DoubleVectorProperty>

      <IdTypeVectorProperty name="BackgroundLabel" command="SetBackgroundLabel"
        label="BackgroundLabel" number_of_elements="1" default_values="1">
        <Documentation>
          Label of the outside of the tissue (1 in MARS segmentations). Label 0 is outside too.
        </Documentation>
      </IdTypeVectorProperty>

      <IdTypeVectorProperty name="MinimumCellVoxels" command="SetMinimumCellVoxels"
        label="MinimumCellVoxels" number_of_elements="1" default_values="8">
        <Documentation>
          Cells with fewer voxels (segmentation fragments; a 2 x 2 x 2 block is 8) are not meshed:
          their space counts as outside, and they are listed in MissingLabels.
        </Documentation>
      </IdTypeVectorProperty>

      <IntVectorProperty name="RandomSeed" command="SetRandomSeed" label="RandomSeed"
        number_of_elements="1" default_values="1">
        <Documentation>
          Seed of the mesher's random numbers: the same seed gives the same mesh (exactly, when
          UseParallel is off).
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="UseParallel" command="SetUseParallel" label="UseParallel"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>
          Mesh on all processor cores (CGAL parallel Mesh_3 with TBB, when this build has it).
          Faster (about a quarter less time on a whole meristem), but parallel runs give meshes
          of the same size and quality, not the same vertices from one run to the next. Off (the
          default), the same image and parameters give exactly the same mesh.
        </Documentation>
      </IntVectorProperty>

      <IdTypeVectorProperty name="MaximumNumberOfVertices" command="SetMaximumNumberOfVertices"
        label="MaximumNumberOfVertices" number_of_elements="1" default_values="2000000"
        panel_visibility="advanced">
        <Documentation>
          Safety limit: the meshing stops with an error when the mesh reaches this many vertices
          (settings asking for too fine a mesh would otherwise run for hours and fill the memory).
        </Documentation>
      </IdTypeVectorProperty>

      <IntVectorProperty name="ProtectJunctions" command="SetProtectJunctions"
        label="ProtectJunctions" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Make the image's junction lines (where three cells meet, the tissue surface and the
          image border included) chains of mesh edges, and their corners mesh points, so that
          walls meet along the image's own smoothed junctions instead of zigzag lines. The mesh
          is then about 1.7 times heavier. The mesh's point array JunctionLine marks the points on
          the lines (their line number), on corners (-2) and elsewhere (-1).
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="JunctionEdgeSize" command="SetJunctionEdgeSize"
        label="JunctionEdgeSize" number_of_elements="1" default_values="15.0"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.5" max="10000" />
        <Documentation>
          Largest distance between consecutive mesh points along a protected junction line, in
          voxels of the smallest spacing (used with ProtectJunctions).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="JunctionBallRadius" command="SetJunctionBallRadius"
        label="JunctionBallRadius" number_of_elements="1" default_values="3.0"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.5" max="10000" />
        <Documentation>
          Smallest size of the protection around a junction line, in voxels (used with
          ProtectJunctions, at most JunctionEdgeSize). Where lines run close together the
          protection shrinks; this bound keeps the mesh near short lines from becoming very
          fine. Larger values give a lighter mesh that follows short lines less closely.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SpacedJunctionBalls" command="SetSpacedJunctionBalls"
        label="SpacedJunctionBalls" number_of_elements="1" default_values="1"
        panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          How the protection of the junction lines is laid out (used with ProtectJunctions): on
          places it evenly along each line, which is fast and keeps the mesh light; off lets
          CGAL refine it until no two lines' protections meet, which takes minutes on a whole
          meristem and makes the mesh heavier.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="JunctionMergeDistance" command="SetJunctionMergeDistance"
        label="JunctionMergeDistance" number_of_elements="1" default_values="0.0"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="20" />
        <Documentation>
          Image corners joined by a junction line shorter than this (voxels) are protected as one
          corner (used with ProtectJunctions; 0 keeps every corner).
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="CoarsenSurface" command="SetCoarsenSurface"
        label="CoarsenSurface" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Coarsen the surface once the cells are meshed: the short edges of the Delaunay
          refinement (fine around the junction lines) are collapsed, the cell corners and
          junction lines kept, so that the triangles are even and the mesh light. Off keeps the
          refinement's triangles.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SurfaceEdgeLength" command="SetSurfaceEdgeLength"
        label="SurfaceEdgeLength" number_of_elements="1" default_values="0.0">
        <DoubleRangeDomain name="range" min="0" max="10000" />
        <Documentation>
          Edge length (voxels) the surface is coarsened to (used with CoarsenSurface): edges
          shorter than four fifths of it are collapsed. 0 (automatic) takes 0.4 times the cube
          root of the mean cell volume (physical: the same length for a cell of N voxels whatever
          the voxels' shape), about 165 triangles per cell at any resolution.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CoarseningDistanceRatio" command="SetCoarseningDistanceRatio"
        label="CoarseningDistanceRatio" number_of_elements="1" default_values="0.3"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.01" max="10" />
        <Documentation>
          How far the coarsened surface, or junction line, may pass from a vertex it
          removes, as a fraction of the facet distance (on the tissue's outer surface, which is
          curved, 0.35 times this). Smaller keeps the walls closer to the refined mesh, with
          more triangles.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="MaximumSeedingRounds" command="SetMaximumSeedingRounds"
        label="MaximumSeedingRounds" number_of_elements="1" default_values="4"
        panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="100" />
        <Documentation>
          How many times cells that came out missing or open are seeded again and the mesh
          refined again before they are reported in MissingLabels.
        </Documentation>
      </IntVectorProperty>

      <OutputPort name="Tissue mesh" index="0" />
      <OutputPort name="Tetrahedra" index="1" />
      <Hints>
        <ShowInMenu category="TissueMesh" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
