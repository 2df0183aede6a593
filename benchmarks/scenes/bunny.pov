// POV-Ray 3.7 twin of a scanray scene (written by benchmarks/scenes/povwriter.py)
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 5 adc_bailout 0.001953125 ambient_light rgb <1,1,1> }
background { color rgb <0.55,0.7,0.9> }
#declare SR_FOV = 32; // scanray's vertical field of view, degrees
#declare SR_ASPECT = image_width / image_height;
camera {
  perspective
  location <-0.9,1.4,4.2>
  sky <0,1,0>
  up y
  right x*SR_ASPECT
  angle degrees(2 * atan(tan(radians(SR_FOV / 2)) * SR_ASPECT))
  look_at <0,0.7,0>
}
light_source { <3,5,4> color rgb <1,1,1> }
#declare M0 = material { texture { pigment { color rgb <1,1,1> } finish { ambient 0.1 diffuse 0.9 } } }
#declare M1 = material { texture { pigment { checker color rgb <0.4,0.4,0.45> color rgb <0.85,0.85,0.85> scale 0.5 } finish { ambient 0.1 diffuse 0.8 } } }
#declare M2 = material { texture { pigment { color rgb <0.85,0.75,0.65> } finish { ambient 0.12 diffuse 0.8 phong 0.25 phong_size 40 } } }
#declare M3 = material { texture { pigment { color rgb <0.9,0.9,0.9> } finish { ambient 0 diffuse 0.05 phong 0.6 phong_size 200 reflection { 0.85 } } } }
plane { <0,1,0>, 0 material { M1 } }
sphere { <-1.35,0.4,-0.6>, 0.4 material { M3 } }
#include "bunny-mesh.inc"
