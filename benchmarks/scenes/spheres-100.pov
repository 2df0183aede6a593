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
#declare M2 = material { texture { pigment { color rgb <0.6893,0.6689,0.9315> } finish { ambient 0.05 diffuse 0.3 phong 0.6 phong_size 80 reflection { 0.5 } } } }
#declare M3 = material { texture { pigment { color rgb <0.3085,0.3033,0.7635> } finish { ambient 0.05 diffuse 0.3 phong 0.6 phong_size 80 reflection { 0.5 } } } }
#declare M4 = material { texture { pigment { color rgb <0.943,0.8409,0.5041> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M5 = material { texture { pigment { color rgb <0.5012,0.9131,0.2945> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M6 = material { texture { pigment { color rgb <0.5308,0.4749,0.838> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M7 = material { texture { pigment { color rgb <0.595,0.9275,0.8934> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M8 = material { texture { pigment { color rgb <0.9359,0.6179,0.544> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
#declare M9 = material { texture { pigment { color rgb <0.5769,0.8874,0.2341> } finish { ambient 0.1 diffuse 0.75 phong 0.3 phong_size 30 } } }
plane { <0,1,0>, 0 material { M1 } }
sphere { <3.074687,1.377634,0.129827>, 0.221359 material { M8 } }
sphere { <1.665325,1.068436,-2.678039>, 0.221359 material { M4 } }
sphere { <-1.032455,1.161274,1.696495>, 0.221359 material { M3 } }
sphere { <3.415277,0.778369,3.064161>, 0.221359 material { M9 } }
sphere { <-0.700858,0.265448,-0.06642>, 0.221359 material { M7 } }
sphere { <-2.87808,0.673093,-1.901065>, 0.221359 material { M7 } }
sphere { <-1.120447,0.395349,-2.13382>, 0.221359 material { M7 } }
sphere { <-1.495088,1.896283,-0.128185>, 0.221359 material { M3 } }
sphere { <2.687069,1.402733,-3.019513>, 0.221359 material { M7 } }
sphere { <3.249132,1.484447,-0.002249>, 0.221359 material { M6 } }
sphere { <1.428174,1.294564,-0.804198>, 0.221359 material { M6 } }
sphere { <1.269999,1.058568,0.365364>, 0.221359 material { M8 } }
sphere { <2.295776,0.812556,1.734184>, 0.221359 material { M5 } }
sphere { <-2.929208,1.893738,-2.233278>, 0.221359 material { M8 } }
sphere { <-3.831608,1.296608,-1.788411>, 0.221359 material { M9 } }
sphere { <-2.885192,0.548027,2.715643>, 0.221359 material { M7 } }
sphere { <-2.805815,1.158382,-3.578462>, 0.221359 material { M8 } }
sphere { <-0.553801,0.290693,-3.624335>, 0.221359 material { M4 } }
sphere { <2.101779,1.63497,-3.167609>, 0.221359 material { M5 } }
sphere { <1.296692,1.601371,-3.116958>, 0.221359 material { M5 } }
sphere { <0.75567,2.149958,0.157245>, 0.221359 material { M9 } }
sphere { <-1.881518,0.969769,-1.145612>, 0.221359 material { M8 } }
sphere { <-2.580231,0.860913,-2.722919>, 0.221359 material { M5 } }
sphere { <-3.738154,1.165698,-1.768738>, 0.221359 material { M2 } }
sphere { <2.215327,2.070451,0.788062>, 0.221359 material { M6 } }
sphere { <2.02337,0.928295,3.996208>, 0.221359 material { M3 } }
sphere { <-0.776792,0.675168,1.245949>, 0.221359 material { M8 } }
sphere { <-2.971322,0.924797,-1.764223>, 0.221359 material { M9 } }
sphere { <2.48097,1.216165,3.571878>, 0.221359 material { M7 } }
sphere { <-3.475851,0.756975,-1.928854>, 0.221359 material { M5 } }
sphere { <1.390347,1.963445,-1.283312>, 0.221359 material { M2 } }
sphere { <-2.841368,0.790303,-3.777012>, 0.221359 material { M2 } }
sphere { <0.275949,1.957912,2.158199>, 0.221359 material { M6 } }
sphere { <3.893216,2.073087,-1.90934>, 0.221359 material { M2 } }
sphere { <0.421174,0.620496,1.918732>, 0.221359 material { M5 } }
sphere { <-3.172221,2.0378,1.464606>, 0.221359 material { M8 } }
sphere { <-0.162009,2.138237,3.426925>, 0.221359 material { M4 } }
sphere { <-0.57481,0.885646,-3.208487>, 0.221359 material { M9 } }
sphere { <-0.820197,1.067691,-3.244738>, 0.221359 material { M6 } }
sphere { <1.00452,1.536416,0.375319>, 0.221359 material { M6 } }
sphere { <-3.439731,2.146622,-0.060457>, 0.221359 material { M4 } }
sphere { <-1.197406,0.908154,0.16638>, 0.221359 material { M8 } }
sphere { <0.952137,1.796476,-0.159559>, 0.221359 material { M5 } }
sphere { <3.069496,0.9283,2.520455>, 0.221359 material { M8 } }
sphere { <-0.925878,0.436325,2.748351>, 0.221359 material { M5 } }
sphere { <-1.232437,2.12785,2.169414>, 0.221359 material { M7 } }
sphere { <-2.038582,2.096073,2.973716>, 0.221359 material { M5 } }
sphere { <-1.44616,0.53148,-2.562206>, 0.221359 material { M6 } }
sphere { <-2.714449,0.337656,2.496194>, 0.221359 material { M2 } }
sphere { <-1.494788,1.332477,-2.621861>, 0.221359 material { M9 } }
sphere { <0.395937,0.573427,-2.090428>, 0.221359 material { M2 } }
sphere { <0.978519,0.469223,-3.457628>, 0.221359 material { M2 } }
sphere { <3.871334,1.065933,-1.146765>, 0.221359 material { M9 } }
sphere { <-2.006107,1.856063,0.839541>, 0.221359 material { M9 } }
sphere { <2.81667,0.835149,1.932504>, 0.221359 material { M2 } }
sphere { <3.765291,1.090589,3.506734>, 0.221359 material { M9 } }
sphere { <0.695402,1.823094,-3.331469>, 0.221359 material { M9 } }
sphere { <-3.695766,1.083806,-0.231175>, 0.221359 material { M9 } }
sphere { <2.860721,0.340169,-2.965067>, 0.221359 material { M8 } }
sphere { <-3.01051,1.293391,3.004149>, 0.221359 material { M2 } }
sphere { <1.207394,0.643916,3.488043>, 0.221359 material { M8 } }
sphere { <-3.170743,1.726254,1.136957>, 0.221359 material { M7 } }
sphere { <1.203969,1.125261,-3.477392>, 0.221359 material { M4 } }
sphere { <2.836008,0.311954,-3.186663>, 0.221359 material { M5 } }
sphere { <3.858992,0.429109,-2.308471>, 0.221359 material { M4 } }
sphere { <-2.343139,0.250133,-0.661721>, 0.221359 material { M2 } }
sphere { <-0.871547,1.388357,-1.622839>, 0.221359 material { M6 } }
sphere { <2.633304,0.833595,1.541378>, 0.221359 material { M5 } }
sphere { <1.839831,0.637677,3.941965>, 0.221359 material { M8 } }
sphere { <-1.379144,1.00511,3.6477>, 0.221359 material { M2 } }
sphere { <-2.869987,1.364511,-0.414652>, 0.221359 material { M2 } }
sphere { <-0.098363,0.713559,-3.097028>, 0.221359 material { M4 } }
sphere { <2.312771,0.361405,-1.258489>, 0.221359 material { M7 } }
sphere { <1.300073,1.117724,1.256041>, 0.221359 material { M6 } }
sphere { <-0.537386,0.971318,-0.825522>, 0.221359 material { M7 } }
sphere { <3.157226,1.885037,-1.815357>, 0.221359 material { M9 } }
sphere { <3.520523,1.775723,-0.187087>, 0.221359 material { M7 } }
sphere { <1.159909,1.499267,-0.547551>, 0.221359 material { M2 } }
sphere { <3.648486,0.867025,-3.708248>, 0.221359 material { M8 } }
sphere { <-0.694683,1.285871,3.594869>, 0.221359 material { M4 } }
sphere { <-2.259658,0.983117,3.581036>, 0.221359 material { M6 } }
sphere { <-0.483363,2.048955,1.252722>, 0.221359 material { M6 } }
sphere { <1.185254,2.081639,-2.236767>, 0.221359 material { M7 } }
sphere { <3.417285,0.810746,-1.437695>, 0.221359 material { M3 } }
sphere { <1.113532,0.987949,-3.256034>, 0.221359 material { M5 } }
sphere { <3.14705,1.422114,-1.784528>, 0.221359 material { M8 } }
sphere { <-3.358661,0.906847,-3.098173>, 0.221359 material { M7 } }
sphere { <0.571759,1.586603,-0.049741>, 0.221359 material { M9 } }
sphere { <2.377032,0.843348,-0.624098>, 0.221359 material { M2 } }
sphere { <2.438997,1.328611,2.641525>, 0.221359 material { M4 } }
sphere { <0.038019,1.098449,3.410216>, 0.221359 material { M6 } }
sphere { <-3.496201,1.785152,2.700877>, 0.221359 material { M3 } }
sphere { <3.324733,1.404489,3.786287>, 0.221359 material { M2 } }
sphere { <2.437641,1.176153,0.863156>, 0.221359 material { M5 } }
sphere { <-3.913889,0.50137,-3.729101>, 0.221359 material { M6 } }
sphere { <-0.14996,1.365676,1.588924>, 0.221359 material { M7 } }
sphere { <2.287349,0.792368,2.129951>, 0.221359 material { M6 } }
sphere { <-1.698256,2.174528,-3.972657>, 0.221359 material { M7 } }
sphere { <2.885671,1.838462,0.959043>, 0.221359 material { M6 } }
sphere { <1.515342,1.571779,0.194598>, 0.221359 material { M9 } }
