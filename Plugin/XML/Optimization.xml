<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="EnergyMeshOptimizer" class="EnergyMeshOptimizer" label="EnergyMeshOptimizer">
      <Documentation
        long_help="Moves the vertices of a tissue mesh (topology unchanged) to fit the segmented image and make cells look like cells: planar walls, straight junction lines, regular triangles (Cerutti and Godin 2015, section 4)."
        short_help="Energy optimisation of a tissue mesh.">
        Optimises the geometry of a tissue mesh made by CellComplexMesher: every vertex takes small
        steps (at most MaximumStep voxels per iteration, and as much again for the volume
        correction) down the sum of five weighted energies:
        image attachment (vertices move to where the pseudo-gradient of the label image is high),
        planarity (vertices move towards the mean plane of each wall they lie on, the outer
        surface included), line (vertices of junction lines are pulled to the mean of their line
        neighbours), triangle quality (triangles become more equilateral) and size (triangle areas
        become more equal). Cell corners found in the image with the same four labels travel in a
        straight line to the image corner over the iterations. The Gradient and Corners inputs are
        optional: without Gradient the image attachment term is off and MaximumStep is in physical
        units instead of voxels; without Corners no corner is pulled to the image. A weight of 0
        switches its term off (e.g. GradientWeight 0 gives the regularity-only variant). The
        output has the same triangles and arrays, plus the point array Displacement (movement of
        each vertex, physical units) and field arrays for plotting convergence: EnergyGradient,
        EnergyPlanarity, EnergyLine, EnergyQuality, EnergySize (each term without its weight) and
        EnergyTotal (the weighted sum that is minimised), one value per iteration (the first is
        the input mesh); RejectedMoves (moves cancelled by the fold-over guard, per iteration),
        InvertedTriangles and DegenerateTriangles (final counts, expected 0), MatchedCorners,
        VolumeError (mean relative volume error of the constrained cells, per iteration),
        VolumeTargets (number of constrained cells).
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <InputArrayDomain name="cell_labels" attribute_type="cell" number_of_components="2" />
        <Documentation>
          The tissue mesh to optimise (CellComplexMesher, first output): triangles with the cell
          array CellLabels giving the two cells on either side of each triangle.
        </Documentation>
      </InputProperty>
      <InputProperty name="Gradient" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData" />
        </DataTypeDomain>
        <Hints>
          <Optional />
        </Hints>
        <Documentation>
          Optional. The pseudo-gradient image of the segmentation (LabelGradientFilter, first
          output, point array LabelGradient). Without it the image attachment term is off, and
          MaximumStep is in physical units. Vertices outside the image are sampled on its border
          (with a warning).
        </Documentation>
      </InputProperty>
      <InputProperty name="Corners" command="SetInputConnection" port_index="2">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Hints>
          <Optional />
        </Hints>
        <Documentation>
          Optional. The cell corners found in the image (LabelGradientFilter, second output, point
          array CornerLabels). Mesh corners touched by the same four cells move to them in a
          straight line over the iterations. Without it every corner follows the energy.
        </Documentation>
      </InputProperty>
      <IntVectorProperty name="Iterations" command="SetIterations" number_of_elements="1" default_values="20">
        <IntRangeDomain name="range" min="0" max="100000" />
        <Documentation>Number of optimisation steps (the paper uses 20), at most 100,000.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MaximumStep" command="SetMaximumStep" number_of_elements="1" default_values="1.0">
        <DoubleRangeDomain name="range" min="0" max="1000" />
        <Documentation>
          Largest move of a vertex in one step, in voxels of the smallest spacing of the Gradient
          image (in physical units when there is no Gradient input), at most 1000. Negative values
          are read as 0.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="LengthUnit" command="SetLengthUnit" number_of_elements="1" default_values="0.0">
        <DoubleRangeDomain name="range" min="0" max="1e30" />
        <Documentation>
          Length in which the energies are measured, in physical units. 0 (the default) uses the
          mean edge length of the input mesh, so that the weights act the same whatever the voxel
          size and the mesh density. The paper's weights give no unit; they balance the terms only
          in a unit tied to the mesh. The value used is in the field array OptimizerLengthUnit.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="AdaptiveStep" command="SetAdaptiveStep" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Give each mesh point its own step, at most MaximumStep (beyond the paper): halved when
          the point's descent direction turns back (it stepped over its best position), grown
          again otherwise. With the paper's fixed step nearly every point moves the full
          MaximumStep at every iteration and ends up to a voxel from its best position. Off gives
          the paper's step.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="VolumeConstraint" command="SetVolumeConstraint" number_of_elements="1" default_values="1.0">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>
          Fraction of each cell's volume error, against its volume in the image, removed after
          every step (beyond the paper). The paper's image attachment cannot hold walls that are
          already within a voxel of the image (its field is nearly flat there), so the shape and
          regularity energies shift them and the cell volumes drift; the constraint adds to each
          step the smallest move that puts the volumes back. It needs the CellVolumes that
          LabelGradientFilter writes with the Gradient. 0 leaves the volumes free, as the paper
          does.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GradientWeight" command="SetGradientWeight" number_of_elements="1" default_values="0.17">
        <DoubleRangeDomain name="range" min="0" max="1e6" />
        <Documentation>
          Weight of the image attachment energy: pulls vertices onto cell walls of the image (needs
          the Gradient input). 0 switches it off.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="PlanarityWeight" command="SetPlanarityWeight" number_of_elements="1" default_values="0.47">
        <DoubleRangeDomain name="range" min="0" max="1e6" />
        <Documentation>Weight of the planarity energy: makes each wall between two cells flat, and each face of a cell's outer surface (the outer surface is split where it folds, into faces whose triangles lie within 40 degrees of the face's mean direction). 0 switches it off.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="LineWeight" command="SetLineWeight" number_of_elements="1" default_values="1.3">
        <DoubleRangeDomain name="range" min="0" max="1e6" />
        <Documentation>Weight of the line energy: straightens the junction lines where three or more cells meet. 0 switches it off.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="QualityWeight" command="SetQualityWeight" number_of_elements="1" default_values="2.0">
        <DoubleRangeDomain name="range" min="0" max="1e6" />
        <Documentation>Weight of the triangle quality energy: keeps triangles close to equilateral. 0 switches it off.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SizeWeight" command="SetSizeWeight" number_of_elements="1" default_values="0.005">
        <DoubleRangeDomain name="range" min="0" max="1e6" />
        <Documentation>Weight of the size energy: makes triangle areas (in square voxels) more equal. 0 switches it off.</Documentation>
      </DoubleVectorProperty>
      <IdTypeVectorProperty name="BackgroundLabel" command="SetBackgroundLabel" number_of_elements="1" default_values="1">
        <Documentation>Label of the outside of the tissue in CellLabels and CornerLabels (label 0 counts as outside too).</Documentation>
      </IdTypeVectorProperty>
      <IntVectorProperty name="PreventFoldOvers" command="SetPreventFoldOvers" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Cancel for one step the moves that would turn a triangle over or shrink it below 1 % of
          its initial area, so the result has no folded triangle. Off gives the paper's plain
          descent.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="KeepImageBorder" command="SetKeepImageBorder" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Cells cut by the border of the image are closed by flat walls on the image box, which
          are not the tissue surface. With this on, mesh points on the image box (within 0.6
          voxel of a box face) only slide along that face, and the box walls do not count in the
          flatness of the cells' outer surface. Off treats them like the real tissue surface.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="HoldJunctions" command="SetHoldJunctions" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          The mesher places mesh points on the image's junction lines (where three cells meet)
          and corners, and marks them in the point array JunctionLine. With this on the corners
          stay there (a corner matched to an image corner travels to it) and the points of a line
          move only along it; the other points follow the energies. Off lets them move like
          every other point.
        </Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="TissueMesh" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
