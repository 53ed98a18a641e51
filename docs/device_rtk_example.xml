<?xml version="1.0"?>
<!DOCTYPE RTKGEOMETRY>
<RTKThreeDCircularGeometry version="3">
  <SourceToIsocenterDistance>600</SourceToIsocenterDistance>
  <SourceToDetectorDistance>900</SourceToDetectorDistance>
  <OutOfPlaneAngle>10</OutOfPlaneAngle>
  <Projection><GantryAngle>0</GantryAngle></Projection>
  <Projection><GantryAngle>45</GantryAngle><ProjectionOffsetX>30</ProjectionOffsetX></Projection>
  <Projection><GantryAngle>90</GantryAngle><InPlaneAngle>15</InPlaneAngle></Projection>
  <Projection><GantryAngle>135</GantryAngle><SourceOffsetY>-20</SourceOffsetY></Projection>
</RTKThreeDCircularGeometry>
