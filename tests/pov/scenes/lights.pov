// A spotlight and an area light over a floor, a sphere and a box (scanray's own test scene)
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 4, -7> look_at <0, 0.6, 0> angle 50 }
background { color rgb <0.1, 0.1, 0.15> }
light_source { <-3, 6, -2> color rgb <0.9, 0.85, 0.8>
  area_light <2, 0, 0>, <0, 0, 2>, 6, 6 }
light_source { <3, 5, -1> color rgb <0.6, 0.6, 0.9>
  spotlight point_at <1, 0, 1> radius 12 falloff 20 tightness 5 }
plane { y, 0 pigment { color rgb <0.8, 0.8, 0.8> } finish { ambient 0.05 diffuse 0.8 } }
sphere { <-0.8, 1, 0.5>, 1 pigment { color rgb <0.9, 0.3, 0.2> }
  finish { ambient 0.05 diffuse 0.7 phong 0.6 phong_size 40 } }
box { <0.5, 0, -0.5>, <1.5, 1.2, 0.5> rotate y*20 pigment { color rgb <0.3, 0.6, 0.9> }
  finish { ambient 0.05 diffuse 0.7 } }
