"""Directives: #declare/#local scopes, conditionals, loops, macros, arrays, includes."""

import pytest

from scanray.errors import SceneError


def test_declare_local_undef(run_pov):
    sp = run_pov("#declare A = 1; #local B = 2; #declare A = A + B; #undef B")
    assert sp.lookup("A") == 3.0 and sp.lookup("B") is None


def test_local_in_macro_does_not_leak_and_declare_is_global(run_pov):
    sp = run_pov("""
    #declare X = 1;
    #macro M(P) #local X = P * 10; #declare G = X; #end
    M(4)
    """)
    assert sp.lookup("X") == 1.0  # the macro's #local X was its own
    assert sp.lookup("G") == 40.0  # #declare wrote the global scope


def test_declare_writes_the_innermost_scope_holding_the_name(run_pov):
    # POV-Ray 3.7 (checked with povray): #declare of a name a macro made #local changes
    # that local, not a global; a lone identifier argument is passed by reference, an
    # expression by value (#declare then writes the macro's own parameter)
    sp = run_pov("""
    #declare G = 1; #declare H = 3;
    #macro M(P) #local L = 5; #declare L = L + 1; #declare Seen = L; #declare P = 42; #end
    M(G)
    M(H + 0)
    #macro Outer(Q) M(Q) #end
    #declare K = 7; Outer(K)
    #declare T = sphere { 0, 1 };
    #macro Grow(S) #declare S = object { S scale 2 } #end
    Grow(T)
    """)
    assert sp.lookup("Seen") == 6.0 and sp.lookup("L") is None
    assert sp.lookup("G") == 42.0 and sp.lookup("H") == 3.0 and sp.lookup("P") is None
    assert sp.lookup("K") == 42.0  # through a reference to a reference
    assert sp.lookup("T").matrix[0, 0] == 2.0


def test_local_at_the_top_of_an_include_file(run_pov):
    sp = run_pov('#declare Y = 5; #include "a.inc" #declare Z = Y;',
                 {"a.inc": "#local Y = 99; #declare Seen = Y;"})
    assert sp.lookup("Seen") == 99.0 and sp.lookup("Z") == 5.0


def test_macro_returns_values_and_recursion(run_pov):
    sp = run_pov("""
    #macro Sq(V) (V * V) #end
    #macro Fact(N) #if (N <= 1) 1 #else N * Fact(N - 1) #end #end
    #declare A = Sq(3) + 1;
    #declare F = Fact(5);
    #macro Opt(A, optional B) #ifdef (B) B #else A #end #end
    #declare O1 = Opt(1, 2); #declare O2 = Opt(1, );
    """)
    assert sp.lookup("A") == 10.0
    assert sp.lookup("F") == 120.0
    assert (sp.lookup("O1"), sp.lookup("O2")) == (2.0, 1.0)


def test_macro_recursion_limit(run_pov):
    with pytest.raises(SceneError, match="nested deeper"):
        run_pov("#macro R(N) R(N + 1) #end #declare A = R(0);")


@pytest.mark.parametrize("v, expected", [(1, 10.0), (2, 20.0), (3, 30.0), (7, 0.0)])
def test_if_elseif_else(run_pov, v, expected):
    sp = run_pov(f"""
    #declare V = {v};
    #if (V = 1) #declare R = 10;
    #elseif (V = 2) #declare R = 20;
    #elseif (V = 3) #if (1) #declare R = 30; #else #declare R = -1; #end
    #else #declare R = 0;
    #end""")
    assert sp.lookup("R") == expected


def test_ifdef_ifndef(run_pov):
    sp = run_pov("#declare D = 1; #ifdef (D) #declare A = 1; #end "
                 "#ifndef (Nope) #declare B = 2; #else #declare B = 3; #end")
    assert (sp.lookup("A"), sp.lookup("B")) == (1.0, 2.0)


@pytest.mark.parametrize("v, expected", [(1, "ab"), (2, "b"), (4, "r"), (9, "e")])
def test_switch_case_range_break_fallthrough(run_pov, v, expected):
    sp = run_pov(f"""
    #declare S = "";
    #switch ({v})
      #case (1) #declare S = concat(S, "a");
      #case (2) #declare S = concat(S, "b"); #break
      #range (3, 5) #declare S = concat(S, "r"); #break
      #else #declare S = concat(S, "e");
    #end""")
    assert sp.lookup("S") == expected


def test_while_and_for(run_pov):
    sp = run_pov("""
    #declare N = 0; #declare I = 0;
    #while (I < 4) #declare J = 0; #while (J < 3) #declare N = N + 1; #declare J = J + 1; #end
      #declare I = I + 1; #end
    #declare S = 0; #for (K, 1, 10, 3) #declare S = S + K; #end
    #declare D = 0; #for (K, 3, 1, -1) #declare D = D * 10 + K; #end
    #declare E = 0; #for (K, 1, 0) #declare E = 1; #end
    #declare B = 0; #while (1) #declare B = B + 1; #if (B = 5) #break #end #end
    """)
    assert sp.lookup("N") == 12.0
    assert sp.lookup("S") == 1 + 4 + 7 + 10
    assert sp.lookup("D") == 321.0
    assert sp.lookup("E") == 0.0
    assert sp.lookup("B") == 5.0


def test_loop_limit_stops_a_runaway_loop(run_pov):
    with pytest.raises(SceneError, match=r"scene.pov:1:\d+: #while ran past 1000 iterations"):
        run_pov("#while (1) #end", max_loop=1000)


def test_arrays(run_pov):
    sp = run_pov("""
    #declare A = array[3] {1, 2, 3};
    #declare A[1] = 20;
    #declare M = array[2][2] {{1, 2}, {3, 4}};
    #declare T = A[0] + A[1] + A[2] + M[1][0] + dimension_size(M, 2) + dimensions(M);
    #declare E = array[2];
    """)
    assert sp.lookup("T") == 1 + 20 + 3 + 3 + 2 + 2
    with pytest.raises(SceneError, match="out of range"):
        run_pov("#declare A = array[2]; #declare A[2] = 1;")
    with pytest.raises(SceneError, match="not initialised"):
        run_pov("#declare A = array[2]; #declare B = A[0];")


def test_include_search_and_cycle(run_pov, tmp_path):
    inc = tmp_path / "lib"
    inc.mkdir()
    (inc / "found.inc").write_text("#declare F = 7;")
    sp = run_pov('#include "found.inc"', include_path=[inc])
    assert sp.lookup("F") == 7.0
    with pytest.raises(SceneError, match="#include cycle"):
        run_pov('#include "a.inc"', {"a.inc": '#include "b.inc"', "b.inc": '#include "a.inc"'})
    with pytest.raises(SceneError, match=r"scene.pov:1:1: #include 'nope.inc': not found"):
        run_pov('#include "nope.inc"')


def test_standard_includes_parse(run_pov):
    sp = run_pov('#include "colors.inc" #include "textures.inc" #include "shapes.inc" '
                 '#include "finish.inc" #include "metals.inc" #include "stones.inc" '
                 '#include "woods.inc" #include "glass.inc" #include "skies.inc" '
                 '#include "math.inc" #include "transforms.inc" #include "rand.inc"')
    assert sp.lookup("Red")[:3] == (1.0, 0.0, 0.0)
    assert sp.lookup("Shiny").specular == 1.0
    assert sp.log == []  # unused declarations cost no warnings


def test_messages(run_pov):
    sp = run_pov('#debug "hello\\n" #warning concat("w", str(1, 0, 0))')
    assert sp.log[0] == "hello" and sp.log[1].endswith("scene.pov:1:18: #warning: w1")
    with pytest.raises(SceneError, match=r"scene.pov:1:1: #error: stop here"):
        run_pov('#error "stop here"')


def test_file_io_is_refused_with_a_warning(run_pov, tmp_path):
    sp = run_pov('#fopen F "out.txt" write #write (F, "x") #fclose F #declare A = 1;')
    assert sp.lookup("A") == 1.0
    assert not (tmp_path / "out.txt").exists()
    assert any("#fopen" in line for line in sp.log)


def test_unclosed_directive(run_pov):
    with pytest.raises(SceneError, match="never closed"):
        run_pov("#if (1) #declare A = 1;")


def test_values_from_arrays_macros_and_old_spellings(run_pov):
    sp = run_pov("""
    #declare T = array[2] { texture { pigment { rgb 1 } }, texture { pigment { rgb 0.5 } } }
    #macro Two(A, B) (A + B) #end
    #declare S = Two(1 2);
    default { finish { ambient 0.25 } }
    #declare Sky = sky_sphere { pigment { rgb <0, 0, 1> } }
    sky_sphere { Sky }
    sphere { 0, 1 texture { T[1] } }
    """)
    assert sp.lookup("S") == 3.0
    assert sp.default_texture.finish.ambient == (0.25, 0.25, 0.25)
    assert [p.color[:3] for p in sp.sky.pigments] == [(0.0, 0.0, 1.0)]
    assert sp.objects[0].texture.pigment.color[:3] == (0.5, 0.5, 0.5)


def test_version(run_pov):
    sp = run_pov("#version 3.5; #declare V = version; #version 3.7;")
    assert sp.lookup("V") == 3.5 and sp.version == 3.7


def test_array_initialiser_commas_optional_and_ifdef_of_an_element(run_pov):
    # lemon.inc (POV-Ray's grenadine scene) leaves out the comma at each line's end: a
    # declared value is a sum, so '<' after a vector starts the next element
    sp = run_pov("""
    #declare B = array[4] { <24.8, 49.8>, <13.0, 31.4>
                            <0.1, 9.4>, <-7.4, 10.7> }
    #declare N = array[3]; #declare N[0] = "a";
    #ifdef (N[0]) #declare D0 = 1; #else #declare D0 = 0; #end
    #ifdef (N[1]) #declare D1 = 1; #else #declare D1 = 0; #end
    """)
    assert sp.lookup("B").items[2] == (0.1, 9.4)
    assert (sp.lookup("D0"), sp.lookup("D1")) == (1.0, 0.0)
