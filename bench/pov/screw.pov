// The paper's Fig. 4 screw, as POV-Ray 3.7 renders it (max_gradient tuned by hand).
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { perspective location <0, 1.5, 9> look_at <0, 0, 0> angle 35*4/3 right -x*4/3 }
// POV-Ray is left-handed; `right -x` makes the image match fray's right-handed camera.
// `angle` is horizontal in POV-Ray: 35 degrees vertical at 4:3 is about 45.5 horizontal.
light_source { <4, 6, 8> color rgb 1 }
light_source { <-6, 2, 4> color rgb 0.3 }
background { color rgb <0.3, 0.3, 0.35> }
#declare P = 1.4;
#declare bbox = function(x, y, z) { max(abs(x) - 1, abs(z) - 1) }
isosurface {
  function { max(bbox(x*cos(P*y) + z*sin(P*y), y, -x*sin(P*y) + z*cos(P*y)), abs(y) - 2) }
  contained_by { box { <-1.5, -2.1, -1.5>, <1.5, 2.1, 1.5> } }
  max_gradient 2.2
  accuracy 0.0005
  pigment { color rgb <0.85, 0.6, 0.25> } finish { phong 0.5 }
}
