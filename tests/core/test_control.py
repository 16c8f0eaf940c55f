"""GCP CSV reading: the formats the README allows (section Input files), and every error naming
its line and field."""

import io

import numpy as np
import pytest
from resect.core.control import ControlPoints, parse_csv, read_csv, write_csv
from resect.core.errors import ResectError

GOOD = "id,x,y,X,Y,Z\n1,-86.15,-68.99,36589.41,25273.32,2195.17\n2,-53.4,82.21,37631.08,31324.51,728.69\n"


def test_delimiters_bom_comments_and_case(tmp_path):
    text = GOOD.replace(",", ";").replace("id;x;y;X;Y;Z", "# a comment\nID;x;y;X;Y;Z")
    path = tmp_path / "g.csv"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    pts = read_csv(path)
    assert pts.ids == ("1", "2") and pts.unit == "mm"
    np.testing.assert_allclose(pts.image[0], [-86.15, -68.99])
    np.testing.assert_allclose(pts.ground[1], [37631.08, 31324.51, 728.69])
    tab = parse_csv(GOOD.replace(",", "\t"))
    np.testing.assert_array_equal(tab.ground, pts.ground)


def test_pixels_sigmas_and_use():
    text = ("id,col,row,X,Y,Z,sx,sy,sX,sY,sZ,use\n"
            "a,10,20,1,2,3,0.5,0.5,0.01,0.01,0.02,1\n"
            "b,30,40,4,5,6,0.5,0.7,0,0,0,check\n"
            "c,50,60,7,8,9,1,1,0.1,0.1,0.1,no\n")
    pts = parse_csv(text)
    assert pts.unit == "px"
    assert pts.roles == ("control", "check", "unused")
    np.testing.assert_allclose(pts.image_sigma[1], [0.5, 0.7])
    np.testing.assert_allclose(pts.ground_sigma[0], [0.01, 0.01, 0.02])
    assert list(pts.used) == [True, False, False] and list(pts.check) == [False, True, False]


def test_write_read_round_trip(tmp_path):
    pts = ControlPoints(ids=["p1", "p2"], image=[[1.25, -2.5], [3, 4]], ground=[[1, 2, 3], [4, 5, 6.125]],
                        roles=("control", "check"))
    write_csv(pts, tmp_path / "out.csv")
    back = read_csv(tmp_path / "out.csv")
    assert back.ids == pts.ids and back.roles == pts.roles
    np.testing.assert_array_equal(back.image, pts.image)
    np.testing.assert_array_equal(back.ground, pts.ground)
    buf = io.StringIO()
    write_csv(pts, buf)
    assert buf.getvalue().startswith("id,x,y,X,Y,Z,use")


@pytest.mark.parametrize("text, match", [
    ("", "the file is empty"),
    ("# only a comment\n", "the file is empty"),
    ("id,x,y,X,Y\n1,0,0,0,0\n", "missing column 'Z'"),
    ("id,x,y,X,Y,Z\n", "no points after the header"),
    ("id,x,y,X,Y,Z\n1,a,0,0,0,0\n", r"line 2, point 1: x is not a number \('a'\)"),
    ("id,x,y,X,Y,Z\n1,0,0,0,0,nan\n", "point 1: Z is not finite"),
    ("id,x,y,X,Y,Z\n1,0,0,0,0,inf\n", "point 1: Z is not finite"),
    ("id,x,y,X,Y,Z\n1,0,0,0,0,0\n1,1,1,1,1,1\n", "point 1: duplicate id"),
    ("id,x,y,X,Y,Z\n1,0,0,0\n", "line 2: 4 fields, the header has 6"),
    ("id,x,y,X,Y,Z,use\n1,0,0,0,0,0,maybe\n", "point 1, use: unknown value 'maybe'"),
    ("id,x,y,col,row,X,Y,Z\n1,0,0,0,0,0,0,0\n", "either x, y"),
    ("id,x,y,X,Y,Z\n,0,0,0,0,0\n", "empty id"),
])
def test_bad_csv_is_named(text, match):
    with pytest.raises(ResectError, match=match):
        parse_csv(text, source="g.csv")


def test_unreadable_files(tmp_path):
    with pytest.raises(ResectError, match="cannot read control file"):
        read_csv(tmp_path / "none.csv")
    p = tmp_path / "latin1.csv"
    p.write_bytes("id,x,y,X,Y,Z\n\xe9,0,0,0,0,0\n".encode("latin-1"))
    with pytest.raises(ResectError, match="not UTF-8"):
        read_csv(p)
