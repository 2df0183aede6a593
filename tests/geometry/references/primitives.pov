// POV-Ray 3.7 twin of a scanray scene (written by benchmarks/scenes/povwriter.py)
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 5 adc_bailout 0.001953125 ambient_light rgb <1,1,1> }
background { color rgb <0.35,0.6,1> }
#declare SR_FOV = 45; // scanray's vertical field of view, degrees
#declare SR_ASPECT = image_width / image_height;
camera {
  perspective
  location <0,2.6,-7>
  sky <0,1,0>
  up y
  right x*SR_ASPECT
  angle degrees(2 * atan(tan(radians(SR_FOV / 2)) * SR_ASPECT))
  look_at <0,0.8,0>
}
light_source { <4,8,-6> color rgb <1,1,1> }
#declare M0 = material { texture { pigment { color rgb <1,1,1> } finish { ambient 0.1 diffuse 0.9 } } }
#declare M1 = material { texture { pigment { checker color rgb <0.25,0.25,0.3> color rgb <0.9,0.9,0.9> scale 1 } finish { ambient 0.1 diffuse 0.8 } } }
#declare M2 = material { texture { pigment { color rgb <0.9,0.15,0.1> } finish { ambient 0.1 diffuse 0.9 phong 0.5 phong_size 60 } } }
#declare M3 = material { texture { pigment { color rgb <0.15,0.75,0.2> } finish { ambient 0.1 diffuse 0.9 phong 0.4 phong_size 40 } } }
#declare M4 = material { texture { pigment { color rgb <0.95,0.75,0.2> } finish { ambient 0.1 diffuse 0.9 phong 0.6 phong_size 80 } } }
#declare M5 = material { texture { pigment { color rgb <0.2,0.35,0.9> } finish { ambient 0.1 diffuse 0.9 phong 0.3 phong_size 32 } } }
#declare M6 = material { texture { pigment { color rgb <0.55,0.6,0.9> } finish { ambient 0.1 diffuse 0.5 phong 0.8 phong_size 100 reflection { 0.4 } } } }
plane { <0,1,0>, 0 material { M1 } }
cylinder { <2.2,0,0.5>, <2.2,1.8,0.5>, 0.55 material { M2 } }
cone { <0,0,1.2>, 0.8, <0,2,1.2>, 0 material { M3 } }
cylinder { <-2.6,0.4,0.4>, <-3.4,0.4,1.78564065>, 0.4 open material { M4 } }
cone { <-1.4,0,-1.2>, 0.2, <-1.4,0.9,-1.2>, 0.5 open material { M5 } }
disc { <0,1.6,3.5>, <0,0,-1>, 1.6, 0.7 material { M6 } }
cylinder { <1,0,-1.6>, <1,0.25,-1.6>, 0.45 material { M4 } }
