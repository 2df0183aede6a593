// 10,000 spheres from two nested #while loops: the parse + interpret benchmark
// (benchmarks/pov_parse.py). Written for scanray; public domain.
#version 3.7;
global_settings { assumed_gamma 1 }
camera { location <0, 60, -90> look_at <0, 0, 0> angle 50 }
light_source { <50, 100, -50> color rgb 1 }
#declare N = 100;
#declare I = 0;
#while (I < N)
  #declare J = 0;
  #while (J < N)
    sphere { <I - N / 2, 0, J - N / 2>, 0.4
      pigment { rgb <I / N, 0.5, J / N> }
      finish { phong 0.5 }
    }
    #declare J = J + 1;
  #end
  #declare I = I + 1;
#end
plane { y, -0.5 pigment { checker rgb 1 rgb 0.2 } }
