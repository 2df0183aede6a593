// scanray's test scene for sky_sphere gradients (issue #15): two gradient layers, the upper
// one partly clear (transmit) and partly filtering, under the sky_sphere's own rotation,
// seen directly and in the mirrors of a sphere and a floor.
//
// -w320 -h240

#version 3.7;

global_settings { assumed_gamma 1 }

camera {
  location <0, 1.6, -5>
  look_at <0, 1.1, 0>
  angle 70
  right x * image_width / image_height
}

light_source { <4, 8, -6> rgb 1 }

// under the sky: shows where its layers let light through
background { rgb <0.05, 0.1, 0.05> }

sky_sphere {
  // y from -1 to 1 onto the map's 0 to 1: warm below the horizon, blue above
  pigment {
    gradient y
    color_map {
      [0.00 rgb <0.9, 0.45, 0.2>]
      [0.50 rgb <1.0, 0.85, 0.6>]
      [0.53 rgb <0.55, 0.7, 1.0>]
      [1.00 rgb <0.1, 0.2, 0.6>]
    }
    scale 2
    translate -y
  }
  // tilted bands, clear between them, repeating four times a unit
  pigment {
    gradient y
    color_map {
      [0.0 rgbt <1, 1, 1, 1>]
      [0.6 rgbt <1, 1, 1, 1>]
      [0.8 rgbf <1, 0.8, 0.8, 0.6>]
      [1.0 rgbt <1, 1, 1, 1>]
    }
    scale 0.25
    rotate z * 15
  }
  rotate y * 10
}

plane {
  y, 0
  pigment { checker rgb 0.7 rgb 0.25 }
  finish { reflection 0.25 }
}

sphere {
  <0, 1, 0>, 1
  pigment { rgb 0.9 }
  finish { ambient 0 diffuse 0.3 reflection 0.6 }
}
