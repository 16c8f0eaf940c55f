"""The DEM chosen in the window: heights of what is drawn in the image, the footprint on the
terrain, and ground points clicked on the map canvas (X, Y from the click, Z from the DEM)."""

import numpy as np
import pytest
from osgeo import gdal
from qgis.core import QgsProject, QgsRasterLayer

# a tilted plane over the textbook's control (bilinear interpolation reproduces it exactly)
Z0, DZX, DZY = 1500.0, 0.05, -0.02
X0, Y0 = 36589.41, 25273.32


def plane(X, Y):
    return Z0 + DZX * (np.asarray(X) - X0) + DZY * (np.asarray(Y) - Y0)


def write_dem(path, x0=35000.0, y1=33000.0, step=10.0, nx=700, ny=1000, crs_wkt=None):
    """A GeoTIFF of the plane's heights at pixel centres (north up)."""
    cols = x0 + (np.arange(nx) + 0.5) * step
    rows = y1 - (np.arange(ny) + 0.5) * step
    z = plane(cols[None, :], rows[:, None]).astype(np.float32)
    ds = gdal.GetDriverByName("GTiff").Create(str(path), nx, ny, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((x0, step, 0.0, y1, 0.0, -step))
    if crs_wkt:
        ds.SetProjection(crs_wkt)
    ds.GetRasterBand(1).WriteArray(z)
    ds.GetRasterBand(1).SetNoDataValue(-9999.0)
    ds.FlushCache()
    ds = None
    return path


@pytest.fixture()
def dem_layer(example, qgis_new_project):
    layer = QgsRasterLayer(str(write_dem(example / "dem.tif")), "dem", "gdal")
    assert layer.isValid()
    QgsProject.instance().addMapLayer(layer)
    return layer


def test_the_dem_choice_is_the_windows_and_the_projects(dock, dem_layer, tmp_path):
    seen = []
    dock.dem_changed.connect(seen.append)
    assert dock.dem_layer() is None  # none chosen: no DEM
    dock.dem_combo.setLayer(dem_layer)
    assert dock.dem_layer() is dem_layer and seen == [dem_layer]
    source = dem_layer.source()
    project = QgsProject.instance()
    path = str(tmp_path / "dem.qgz")
    assert project.write(path)
    project.clear()
    assert dock.dem_layer() is None
    assert project.read(path)
    restored = dock.dem_layer()
    assert restored is not None and restored.source() == source
    # the layer removed: no DEM, and the dependents told
    seen.clear()
    project.removeMapLayer(restored.id())
    assert dock.dem_layer() is None and seen and seen[-1] is None
    dock.dem_changed.disconnect(seen.append)
