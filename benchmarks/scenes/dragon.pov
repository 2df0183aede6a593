// POV-Ray 3.7 twin of a scanray scene (written by benchmarks/scenes/povwriter.py)
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 4 adc_bailout 0.001953125 ambient_light rgb <1,1,1> }
background { color rgb <0.55,0.7,0.9> }
#declare SR_FOV = 40; // scanray's vertical field of view, degrees
#declare SR_ASPECT = image_width / image_height;
camera {
  perspective
  location <-9.3114,12.2648,25.5828>
  sky <0,1,0>
  up y
  right x*SR_ASPECT
  angle degrees(2 * atan(tan(radians(SR_FOV / 2)) * SR_ASPECT))
  look_at <0,4.96995,0>
}
light_source { <17.8004,29.2432,21.0368> color rgb <1,1,1> }
#declare M0 = material { texture { pigment { color rgb <1,1,1> } finish { ambient 0.1 diffuse 0.9 } } }
#declare M1 = material { texture { pigment { checker color rgb <0.35,0.35,0.35> color rgb <0.75,0.75,0.75> scale 2 } finish { ambient 0.1 diffuse 0.8 } } }
#declare M2 = material { texture { pigment { color rgb <0.45,0.7,0.5> } finish { ambient 0.1 diffuse 0.8 phong 0.3 phong_size 50 } } }
plane { <0,1,0>, -0.0014 material { M1 } }
#include "dragon-mesh.inc"
