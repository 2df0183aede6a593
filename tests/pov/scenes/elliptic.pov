// scanray's test scene for cylinders, cones and discs under transforms that make their
// cross-sections ellipses (issue #15): scanray draws these as smooth triangle meshes; the
// one stretched along its own axis only stays a true cylinder.
//
// -w320 -h240

#version 3.7;

global_settings { assumed_gamma 1 }

camera {
  location <0, 3, -9>
  look_at <0, 0.6, 0>
  angle 55
  right x * image_width / image_height
}

light_source { <-5, 10, -8> rgb 1 }
light_source { <6, 4, -3> rgb 0.4 shadowless }

background { rgb <0.3, 0.4, 0.55> }

plane { y, 0 pigment { rgb <0.8, 0.8, 0.75> } }

#declare Shiny = finish { phong 0.6 phong_size 30 }

// capped, elliptic across its axis
cylinder {
  <0, 0, 0>, <0, 1.2, 0>, 0.6
  scale <1.8, 1, 0.7>
  rotate y * 25
  translate <-2.6, 0, 0.5>
  pigment { rgb <0.9, 0.3, 0.2> } finish { Shiny }
}

// open, lying down, so its inside shows
cylinder {
  <-0.8, 0, 0>, <0.8, 0, 0>, 0.5 open
  scale <1, 0.6, 1.5>
  rotate y * -30
  translate <0, 0.3, -1.4>
  pigment { rgb <0.3, 0.8, 0.4> } finish { Shiny }
}

// a cone with an elliptic base, tipped over
cone {
  <0, 0, 0>, 0.8, <0, 1.6, 0>, 0.2
  scale <1, 1, 0.5>
  rotate x * -20
  translate <2.5, 0, 0.8>
  pigment { rgb <0.3, 0.45, 0.95> } finish { Shiny }
}

// sheared by a matrix: an oblique cylinder
cylinder {
  <0, 0, 0>, <0, 1.5, 0>, 0.4
  matrix <1, 0, 0,  0.5, 1, 0,  0, 0, 1,  0, 0, 0>
  translate <0.2, 0, 1.8>
  pigment { rgb <0.95, 0.8, 0.3> } finish { Shiny }
}

// stretched along its own axis only: still circular
cylinder {
  <0, 0, 0>, <0, 0.5, 0>, 0.35
  scale <1, 3, 1>
  translate <-0.9, 0, 2.8>
  pigment { rgb 0.9 } finish { Shiny }
}

// an elliptic ring standing up
disc {
  <0, 0, 0>, z, 0.7, 0.35
  scale <1.4, 0.8, 1>
  translate <1.2, 1.9, 3>
  pigment { rgb <0.8, 0.4, 0.9> }
}
