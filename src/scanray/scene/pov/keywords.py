"""POV-Ray 3.7's reserved words, by the role they play in expressions (interp.py).

Keywords are case-sensitive and reserved: an identifier may not be spelt like one. Words
outside these lists are identifiers. The lists follow POV-Ray 3.7's reserved words
(source/parser/reservedwords.cpp); words this reader does not interpret are still reserved
so that a scene using them parses and gets one "unsupported" warning.
"""

#: Built-in functions, only ever followed by ``(``.
FUNCTIONS = frozenset("""
abs acos acosh asc asin asinh atan atan2 atanh ceil chr concat cos cosh defined degrees
dimension_size dimensions div max_extent min_extent exp file_exists floor inside int
internal ln log max min mod
pow prod radians rand seed select sin sinh sqrt str strcmp strlen strlwr strupr substr sum
tan tanh trace val vaxis_rotate vcross vdot vlength vnormalize vrotate vstr vturbulence
bitwise_and bitwise_or bitwise_xor
""".split())

#: Constants and read-only values usable as an expression on their own.
CONSTANTS = frozenset("""
pi tau true false yes no on off x y z t u v image_width image_height clock clock_delta
clock_on frame_number initial_clock final_clock initial_frame final_frame version
""".split())

#: Colour models: a prefix taking one expression (``rgb <1, 0, 0>``, ``rgbt 0.5``).
COLOR_MODELS = frozenset("rgb rgbf rgbt rgbft srgb srgbf srgbt srgbft".split())

#: Colour components after ``color`` (``color red 1 green 0.5``), also dot names.
COMPONENTS = frozenset("red green blue filter transmit gray".split())

#: Every other reserved word: object, modifier and setting names.
WORDS = frozenset("""
aa_level aa_threshold absorption accuracy adaptive adc_bailout agate agate_turb
albedo alpha ambient ambient_light angle aoi aperture append arc_angle area_illumination
area_light array ascii assumed_gamma autostop average b_spline background bezier_spline
bicubic_patch black_hole blob blur_samples bounded_by box boxed bozo brick brick_size
brightness brilliance bump_map bump_size bumps camera caustics cells charset checker
circular clipped_by collect color_map colour_map component composite cone confidence
conic_sweep conserve_energy contained_by control0 control1 coords count crackle crand
cube cubic cubic_spline cubic_wave cutaway_textures cylinder cylindrical density
density_file density_map dents df3 difference diffuse direction disc dispersion
dispersion_samples dist_exp distance double_illuminate eccentricity emission error_bound
evaluate expand_thresholds exponent exterior extinction face_indices facets fade_color
fade_colour fade_distance fade_power falloff falloff_angle finish fisheye flatness flip
focal_point fog fog_alt fog_offset fog_type form frequency fresnel function gather
global_lights global_settings gradient granite gray_threshold height_field hexagon
hf_gray_16 hierarchy hollow hypercomplex image_map image_pattern importance
include_file inside_vector interior interior_texture interpolate intersection intervals
inverse ior irid irid_wavelength isosurface jitter jpeg julia julia_fractal lambda
lathe leopard light_group light_source linear_spline linear_sweep load_file location
look_at looks_like low_error_factor magnet major_radius mandel map_type marble material
material_map matrix max_extent max_gradient max_intersections max_iteration max_sample
max_trace max_trace_level media media_attenuation media_interaction merge mesh mesh2
metallic method metric minimum_reuse mm_per_unit mortar natural_spline nearest_count
no no_bump_scale no_image no_radiosity no_reflection no_shadow noise_generator normal
normal_indices normal_map normal_vectors number_of_waves object octaves offset omega
omnimax once onion open orient orientation orthographic panoramic parallel parametric
pass_through pattern perspective pgm phase phong phong_size photons pigment
pigment_map pigment_pattern planar plane png point_at poly poly_wave polygon polynomial
pot pov precision precompute pretrace_end pretrace_start prism projected_through pwr
quadratic_spline quadric quartic quaternion quick_color quick_colour quilted radial
radiosity radius rainbow ramp_wave range_divider ratio reciprocal recursion_limit
reflection reflection_exponent refraction render repeat ripples rotate roughness
samples save_file scale scallop_wave scattering shadowless shape spherical sky
sky_sphere slice slope slope_map smooth smooth_triangle solid sor spacing specular
sphere sphere_sweep spherical spiral1 spiral2 spline split_union spotlight spotted
square sturm subsurface superellipsoid sys text texture texture_list texture_map tga
thickness threshold tiff tightness tile2 tiles tolerance toroidal torus transform
translate translucency triangle triangle_wave triangular ttf turb_depth turbulence type
ultra_wide_angle up use_alpha use_color use_colour use_index utf8 uv_indices uv_mapping
uv_vectors v_steps variance vertex_vectors warp water_level waves width wood wrinkles
write x_steps y_steps
""".split()) - FUNCTIONS - CONSTANTS - COLOR_MODELS - COMPONENTS
