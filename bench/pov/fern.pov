// The paper's Fig. 1 Fern macro, as POV-Ray 3.7 renders it: the twin of scenes/fern.py
// (same cones, camera, light and ground). Depth from the command line: Declare=Depth=10.
#version 3.7;
global_settings { assumed_gamma 1.0 }
#ifndef (Depth) #declare Depth = 8; #end
// fray's look_at(eye, target, fov=40) is a vertical angle; POV-Ray's angle is horizontal.
camera { perspective location <0, 3.6, 10.5> look_at <0, 3, 0>
         angle 2*degrees(atan(tan(radians(20))*4/3)) right -x*4/3 }
light_source { <-4, 10, 8> color rgb 1 }
background { color rgb <0.85, 0.87, 0.92> }
plane { y, 0 pigment { color rgb <0.75, 0.72, 0.66> } }
#macro Fern(P0, P1, R, Depth)
  cone { P0, R, P1, 0.8*R }
  #if (Depth > 0)
    #local D = P1 - P0;
    #local P2 = P0 + 0.5*D;
    Fern(P1, P1 + 0.9*vrotate(D, 3*z), 0.8*R, Depth - 1)
    Fern(P1, P1 + 0.3*vrotate(D, 45*z), 0.8*R, Depth - 1)
    Fern(P2, P2 + 0.4*vrotate(D, -45*z), 0.9*R, Depth - 1)
  #end
#end
union { Fern(<0, 0, 0>, <0, 1, 0>, 0.04, Depth)
        pigment { color rgb <0.25, 0.6, 0.2> } finish { phong 0.2 } }
