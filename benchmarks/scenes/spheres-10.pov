// POV-Ray 3.7 twin of a scanray scene (written by benchmarks/scenes/povwriter.py)
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 4 adc_bailout 0.001953125 ambient_light rgb <1,1,1> }
background { color rgb <0.5,0.65,0.85> }
#declare SR_FOV = 40; // scanray's vertical field of view, degrees
#declare SR_ASPECT = image_width / image_height;
camera {
  perspective
  location <0,6.5,-9.5>
  sky <0,1,0>
  up y
  right x*SR_ASPECT
  angle degrees(2 * atan(tan(radians(SR_FOV / 2)) * SR_ASPECT))
  look_at <0,0.6,0>
}
light_source { <6,10,-4> color rgb <1,1,1> }
#declare M0 = material { texture { pigment { color rgb <1,1,1> } finish { ambient 0.1 diffuse 0.9 } } }
#declare M1 = material { texture { pigment { checker color rgb <0.3,0.3,0.35> color rgb <0.8,0.8,0.8> scale 1 } finish { ambient 0.1 diffuse 0.8 } } }
#declare M2 = material { texture { pigment { color rgb <0.3422,0.9499,0.64> } finish { ambient 0.05 diffuse 0.3 phong 0.6 phong_size 80 reflection { 0.5 } } } }
#declare M3 = material { texture { pigment { color rgb <0.8263,0.3993,0.2844> } finish { ambient 0.05 diffuse 0.3 phong 0.6 phong_size 80 reflection { 0.5 } } } }
#declare M4 = material { texture { pigment { color rgb <0.7895,0.59,0.9022> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M5 = material { texture { pigment { color rgb <0.6834,0.3468,0.5812> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M6 = material { texture { pigment { color rgb <0.708,0.7867,0.4148> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M7 = material { texture { pigment { color rgb <0.7937,0.5161,0.8352> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M8 = material { texture { pigment { color rgb <0.6458,0.3177,0.9003> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M9 = material { texture { pigment { color rgb <0.6847,0.2961,0.8916> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
plane { <0,1,0>, 0 material { M1 } }
sphere { <-3.183658,1.428434,-1.234776>, 0.7 material { M3 } }
sphere { <-3.08387,1.331032,-1.772841>, 0.7 material { M2 } }
sphere { <-1.547832,2.255201,-3.563297>, 0.7 material { M6 } }
sphere { <1.425062,1.97177,-1.639676>, 0.7 material { M2 } }
sphere { <-3.385196,2.08218,-2.821232>, 0.7 material { M2 } }
sphere { <2.232937,2.451657,-0.261354>, 0.7 material { M7 } }
sphere { <-3.925084,2.047683,0.370761>, 0.7 material { M8 } }
sphere { <3.527434,1.668802,0.013493>, 0.7 material { M7 } }
sphere { <0.066205,1.448412,-3.42389>, 0.7 material { M3 } }
sphere { <0.538784,1.315178,0.249294>, 0.7 material { M4 } }
