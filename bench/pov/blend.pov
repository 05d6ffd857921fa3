// The paper's Fig. 5 Ricci blend of two cylinders, as POV-Ray 3.7 renders it.
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { perspective location <5, 4, 7> look_at <0, 0, 0> angle 40*4/3 right -x*4/3 }
light_source { <6, 8, 6> color rgb 1 }
light_source { <-6, 3, 2> color rgb 0.3 }
background { color rgb <0.35, 0.35, 0.4> }
#declare K = 1.7;
#declare axcyl = function(a, b) { a*a + b*b - 1 }
#declare g1 = function(x, y, z) { axcyl(y, z) + 1 }
#declare g2 = function(x, y, z) { axcyl(x, z) + 1 }
isosurface {
  function { max(pow(pow(g1(x, y, z), -K) + pow(g2(x, y, z), -K), -1/K) - 1,
                 abs(x) - 2.5, abs(y) - 2.5) }
  contained_by { box { <-2.6, -2.6, -3.5>, <2.6, 2.6, 3.5> } }
  max_gradient 2.5
  accuracy 0.0005
  pigment { color rgb <0.3, 0.55, 0.9> } finish { phong 0.5 }
}
