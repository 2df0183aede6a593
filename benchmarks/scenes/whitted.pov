// POV-Ray 3.7 twin of a scanray scene (written by benchmarks/scenes/povwriter.py)
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 6 adc_bailout 0.001953125 ambient_light rgb <1,1,1> }
background { color rgb <0.35,0.6,1> }
#declare SR_FOV = 45; // scanray's vertical field of view, degrees
#declare SR_ASPECT = image_width / image_height;
camera {
  perspective
  location <0,1.2,-6>
  sky <0,1,0>
  up y
  right x*SR_ASPECT
  angle degrees(2 * atan(tan(radians(SR_FOV / 2)) * SR_ASPECT))
  look_at <0,1,0>
}
light_source { <4,8,-6> color rgb <1,1,1> }
#declare M0 = material { texture { pigment { color rgb <1,1,1> } finish { ambient 0.1 diffuse 0.9 } } }
#declare M1 = material { texture { pigment { checker color rgb <1,1,0.1> color rgb <1,0.1,0.1> scale 1 } finish { ambient 0.1 diffuse 0.8 } } }
#declare M2 = material { texture { pigment { color rgb <0.9,0.9,0.9> } finish { ambient 0 diffuse 0.1 phong 0.8 phong_size 100 reflection { 0.8 } } } }
#declare M3 = material { texture { pigment { color rgbf <1,1,1,0.9> } finish { ambient 1 diffuse 0 phong 0.8 phong_size 200 reflection { 0.1 } } } interior { ior 1.5 } }
plane { <0,1,0>, 0 material { M1 } }
sphere { <-0.8,1,1.5>, 1 material { M2 } }
sphere { <0.7,0.8,-0.5>, 0.8 material { M3 } }
