<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="SyntheticTissueSource" class="SyntheticTissueSource" label="SyntheticTissueSource">
      <Documentation
        long_help="A synthetic shoot apical meristem: a dome of convex cells in layers, with its exact cell corners and volumes."
        short_help="Synthetic meristem with ground truth.">
        Makes a dome-shaped tissue like a shoot apical meristem: a label image where the
        exterior is label 1 (all around the dome, flat base included) and the cells are labelled
        2..N+1. Cells are arranged in layers (L1 just under the surface, L2, ..., the last layer
        filling the core); each cell is the region closest to its own seed point, so cells are
        convex and their corners are known exactly. Outputs: the label image; the exact cell
        corners (points where 4 cells meet inside, or 3 cells meet the outside on the surface,
        with their labels in CornerLabels); and a table of the cells (label, volume from the
        voxels, exact volume, seed position, layer, whether the cell touches the outside).
        The same parameters always give the same tissue.
      </Documentation>
      <OutputPort name="Image" index="0" />
      <OutputPort name="Corners" index="1" />
      <OutputPort name="Cells" index="2" />

      <IntVectorProperty name="NumberOfCells" command="SetNumberOfCells" number_of_elements="1"
        default_values="100" label="NumberOfCells">
        <IntRangeDomain name="range" min="1" max="60000" />
        <Documentation>
          How many cells the tissue has (1 to 60000). The dome is sized to hold them.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="CellSize" command="SetCellSize" number_of_elements="1"
        default_values="14" label="CellSize">
        <DoubleRangeDomain name="range" min="3" max="1000" />
        <Documentation>
          Mean cell diameter, in voxels of the smallest voxel side (the diameter of a sphere
          of the mean cell volume). Real meristem segmentations have cells of about 20 to 40
          voxels across. The image may not exceed 512^3 voxels.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="NumberOfLayers" command="SetNumberOfLayers" number_of_elements="1"
        default_values="3" label="NumberOfLayers">
        <IntRangeDomain name="range" min="1" max="64" />
        <Documentation>
          Number of cell layers: layers 1 .. n-1 are sheets of cells parallel to the dome
          surface (L1 is the outermost), the last layer fills the core of the dome.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="Spacing" command="SetSpacing" number_of_elements="3"
        default_values="1 1 1" label="Spacing">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Voxel size along x, y and z (e.g. 0.2 0.2 0.4 micrometres for a confocal stack).
          Unequal sizes are allowed: the cells keep their physical shape and the voxel grid
          is laid over them at this spacing.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="RandomSeed" command="SetRandomSeed" number_of_elements="1"
        default_values="1" label="RandomSeed">
        <Documentation>
          Seed of the random arrangement of the cells: the same seed gives the same tissue,
          another seed another tissue.
        </Documentation>
      </IntVectorProperty>

      <Hints>
        <ShowInMenu category="TissueMesh" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
