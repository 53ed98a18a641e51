<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="OpenVDBReader" class="vtkOpenVDBReader" label="OpenVDB Reader">
      <Documentation short_help="Read a grid of an OpenVDB file as image data.">
        Reads one grid of a .vdb file (the first by default) as vtkImageData over its active
        bounding box; level sets can be turned into densities.
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1" panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The .vdb file.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="GridName" command="SetGridName" number_of_elements="1" default_values="">
        <Documentation>The grid to read (empty: the first).</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="LevelSetToDensity" command="SetLevelSetToDensity" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Turn a level set (narrow band) into a density inside the surface.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ReaderFactory extensions="vdb" file_description="OpenVDB Files"/>
      </Hints>
    </SourceProxy>
    <SourceProxy name="OpenVDBSparseReader" class="vtkOpenVDBSparseReader" label="OpenVDB Sparse Reader">
      <Documentation short_help="Read the active blocks of an OpenVDB grid, never the dense box.">
        Reads the blocks of one grid that hold active voxels as a partitioned dataset of image data
        (background 0 elsewhere): memory follows the occupied blocks, not the bounding box.
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1" panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The .vdb file.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="GridName" command="SetGridName" number_of_elements="1" default_values="">
        <Documentation>The grid to read (empty: the first).</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="LevelSetToDensity" command="SetLevelSetToDensity" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Turn a level set (narrow band) into a density inside the surface.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ReaderFactory extensions="vdb" file_description="OpenVDB Files (sparse blocks)"/>
      </Hints>
    </SourceProxy>
    <SourceProxy name="NIfTIImageReader" class="vtkNIFTIImageReader" label="NIfTI Image Reader">
      <Documentation short_help="Read a NIfTI-1/NIfTI-2 volume (.nii, .nii.gz) with VTK's reader.">
        VTK's vtkNIFTIImageReader: .nii, .nii.gz and .hdr/.img pairs, scaled by the file's slope and
        intercept. It reads any sub-extent, so in parallel each rank reads only its slab.
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1" panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The NIfTI file.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ReaderFactory extensions="nii nii.gz hdr img" file_description="NIfTI Files (VTK reader)"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
  <ProxyGroup name="filters">
    <SourceProxy name="SplineWaveletPyramid" class="vtkSplineWaveletPyramid" label="Spline Wavelet Pyramid">
      <Documentation short_help="The L2-optimal spline wavelet pyramid of an image.">
        B-spline coefficients of the image's interpolating spline (level 0) and of its L2 projections
        onto coarser spline spaces (levels 1..J), with the details between them, as a multiblock
        of image data (docs/method.md).
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups"><Group name="sources"/><Group name="filters"/></ProxyGroupDomain>
        <DataTypeDomain name="input_type"><DataType value="vtkImageData"/></DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="point" number_of_components="1"/>
      </InputProperty>
      <IntVectorProperty name="NumberOfLevels" command="SetNumberOfLevels" number_of_elements="1" default_values="3">
        <IntRangeDomain name="range" min="-1" max="16"/>
        <Documentation>REDUCE steps (-1: as many as the size allows).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SplineDegree" command="SetSplineDegree" number_of_elements="1" default_values="3">
        <EnumerationDomain name="enum"><Entry value="1" text="1"/><Entry value="3" text="3 (cubic)"/><Entry value="5" text="5"/></EnumerationDomain>
        <Documentation>Degree of the B-splines.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Precision" command="SetOutputScalarType" number_of_elements="1" default_values="10">
        <EnumerationDomain name="enum"><Entry value="10" text="float"/><Entry value="11" text="double"/></EnumerationDomain>
        <Documentation>Scalar type of the coefficients.</Documentation>
      </IntVectorProperty>
    </SourceProxy>
  </ProxyGroup>
  <ProxyGroup name="representations">
    <RepresentationProxy name="WaveletSplatXRayRepresentation" class="vtkWaveletSplatRepresentation"
      processes="client|renderserver|dataserver" base_proxygroup="representations"
      base_proxyname="UniformGridVolumeRepresentation">
      <Documentation>
        The X-ray (line integrals) of the volume by least-squares wavelet splats: coarse levels
        while the camera moves, the requested level or the error budget's choice when still.
      </Documentation>
      <IntVectorProperty name="SplatLevel" command="SetSplatLevel" number_of_elements="1" default_values="0"
        panel_visibility="default">
        <IntRangeDomain name="range" min="0" max="8"/>
        <Documentation>Pyramid level of still renders (0: full resolution).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SplatStep" command="SetSplatStep" number_of_elements="1" default_values="1"
        panel_visibility="default">
        <DoubleRangeDomain name="range" min="0.25" max="4"/>
        <Documentation>Grid step h of level 0 in voxels (the grid step of level j is 2^j h).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SplatGridDegree" command="SetGridDegree" number_of_elements="1" default_values="3"
        panel_visibility="default">
        <EnumerationDomain name="enum">
          <Entry value="0" text="0"/><Entry value="1" text="1"/><Entry value="3" text="3"/><Entry value="5" text="5"/>
        </EnumerationDomain>
        <Documentation>Degree of the grid B-splines.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SplatErrorBudget" command="SetErrorBudget" number_of_elements="1" default_values="0"
        panel_visibility="default">
        <DoubleRangeDomain name="range" min="0" max="0.5"/>
        <Documentation>Relative error budget of still renders (0: off); the cheapest level and h that meet it.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SplatInteractiveErrorBudget" command="SetInteractiveErrorBudget"
        number_of_elements="1" default_values="0" panel_visibility="default">
        <DoubleRangeDomain name="range" min="0" max="0.5"/>
        <Documentation>The same for interactive renders (0: the level that fits the frame time).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SplatHounsfieldInput" command="SetHounsfieldInput" number_of_elements="1"
        default_values="0" panel_visibility="default">
        <BooleanDomain name="bool"/>
        <Documentation>The input is a CT in Hounsfield units: draw the line integrals of the attenuation
          mu = W (1 + HU / 1000), clamped at 0 (as wsplat render --hu).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SplatMuWater" command="SetMuWater" number_of_elements="1" default_values="0.0193"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1e-6"/>
        <Documentation>The attenuation of water W per world unit of the spacing (0.0193 per mm).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SplatInteractiveLevel" command="SetInteractiveLevel" number_of_elements="1"
        default_values="-1" panel_visibility="default">
        <IntRangeDomain name="range" min="-1" max="8"/>
        <Documentation>Level of interactive renders (-1: from the frame time or the budget).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SplatExactPerspective" command="SetExactPerspective" number_of_elements="1"
        default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Perspective cameras: the exact cone beam along every pixel's ray (on), or the
          faster parallel projection through the volume centre (off).</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="SplatProjectionFileName" command="SetProjectionFileName" number_of_elements="1"
        default_values="" panel_visibility="never">
        <Documentation>Where rank 0 writes the float X-ray (line integrals) of every render, as .vti
          (empty: nowhere); for regression tests.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="SplatLastLevel" command="GetLastLevel" information_only="1">
        <SimpleIntInformationHelper/>
        <Documentation>The level of the last frame.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SplatLastInteractive" command="GetLastInteractive" information_only="1">
        <SimpleIntInformationHelper/>
        <Documentation>1 when the last frame was an interactive one.</Documentation>
      </IntVectorProperty>
    </RepresentationProxy>
    <Extension name="UniformGridRepresentation">
      <RepresentationType subproxy="WaveletSplatXRay" text="Wavelet Splat X-ray"/>
      <SubProxy>
        <Proxy name="WaveletSplatXRay" proxygroup="representations" proxyname="WaveletSplatXRayRepresentation"/>
        <ShareProperties subproxy="VolumeRepresentation">
          <Exception name="Input"/>
          <Exception name="Visibility"/>
        </ShareProperties>
        <ExposedProperties>
          <Property name="SplatLevel"/>
          <Property name="SplatStep"/>
          <Property name="SplatGridDegree"/>
          <Property name="SplatErrorBudget"/>
          <Property name="SplatInteractiveErrorBudget"/>
          <Property name="SplatInteractiveLevel"/>
          <Property name="SplatHounsfieldInput"/>
          <Property name="SplatMuWater"/>
          <Property name="SplatExactPerspective"/>
          <Property name="SplatProjectionFileName"/>
          <Property name="SplatLastLevel"/>
          <Property name="SplatLastInteractive"/>
        </ExposedProperties>
      </SubProxy>
    </Extension>
  </ProxyGroup>
</ServerManagerConfiguration>
