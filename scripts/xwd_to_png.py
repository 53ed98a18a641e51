#!/usr/bin/python3
"""Convert an X window dump (xwd -root, 32 bits a pixel, as Xvfb gives) to PNG with VTK."""
import struct, sys
import vtk
data = open(sys.argv[1], 'rb').read()
h = struct.unpack('>25I', data[:100])
header_size, version, fmt, depth, width, height = h[0], h[1], h[2], h[3], h[4], h[5]
bpl = h[12]; bpp = h[11]; ncolors = h[19]; byte_order = h[7]
off = header_size + ncolors * 12

img = vtk.vtkImageData(); img.SetDimensions(width, height, 1)
arr = vtk.vtkUnsignedCharArray(); arr.SetNumberOfComponents(3); arr.SetNumberOfTuples(width * height)
for y in range(height):
    row = data[off + y * bpl: off + y * bpl + width * 4]
    for x in range(width):
        b, g, r, a = row[4*x:4*x+4] if byte_order == 0 else row[4*x:4*x+4][::-1]
        arr.SetTuple3((height - 1 - y) * width + x, r, g, b)
img.GetPointData().SetScalars(arr)
w = vtk.vtkPNGWriter(); w.SetFileName(sys.argv[2]); w.SetInputData(img); w.Write()
