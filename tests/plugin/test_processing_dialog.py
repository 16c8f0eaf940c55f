"""The algorithms in Processing's own dialogs (offscreen): the single and the batch dialog build a
widget for every parameter, and what the dialog hands over with its defaults runs."""

import json
from pathlib import Path

import pytest
from qgis.core import QgsApplication, QgsProcessingContext
from resect.core.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[2]
TEXTBOOK = ROOT / "resources" / "examples" / "textbook"
ALGORITHMS = ("resect:resection", "resect:writemetadata", "resect:exportorientations")


@pytest.fixture()
def registry(processing, qgis_iface, monkeypatch):
    """The registry with the provider (conftest's ``processing``); the iface stub given the
    browserModel() Processing's panel asks for."""
    monkeypatch.setattr(qgis_iface, "browserModel", lambda: None, raising=False)
    return QgsApplication.processingRegistry()


@pytest.mark.parametrize("alg_id", ALGORITHMS)
def test_dialogs_build(registry, qtbot, alg_id):
    from processing.gui.AlgorithmDialog import AlgorithmDialog
    from processing.gui.BatchAlgorithmDialog import BatchAlgorithmDialog

    alg = registry.algorithmById(alg_id)
    dialog = AlgorithmDialog(alg.create(), False, None)
    qtbot.addWidget(dialog)
    wrappers = dialog.mainWidget().wrappers
    inputs = [p.name() for p in alg.parameterDefinitions() if not p.isDestination()]
    assert inputs and all(name in wrappers for name in inputs)
    batch = BatchAlgorithmDialog(alg.create())
    qtbot.addWidget(batch)
    assert batch.mainWidget().tblParameters.rowCount() >= 1


def test_dialog_defaults_run(registry, qtbot, tmp_path):
    """Only the control file and the camera filled in: the dialog's other values (NULL fields, unset
    numbers, enum strings, temporary outputs) pass the checks and give the core's report."""
    from processing.gui.AlgorithmDialog import AlgorithmDialog
    from qgis import processing

    dialog = AlgorithmDialog(registry.algorithmById("resect:resection").create(), False, None)
    qtbot.addWidget(dialog)
    panel, context = dialog.mainWidget(), QgsProcessingContext()
    panel.wrappers["CONTROL_FILE"].setParameterValue(str(TEXTBOOK / "gcps.csv"), context)
    panel.wrappers["CAMERA"].setParameterValue(str(TEXTBOOK / "camera.json"), context)
    params = panel.createProcessingParameters()
    assert (params["METHOD"], params["ANGLES"], params["FRAME"], params["SNOOP"]) == ("auto", "pok", "auto",
                                                                                      "flag")
    res = processing.run("resect:resection", params)
    out = tmp_path / "cli.json"
    assert cli_main(["solve", str(TEXTBOOK / "gcps.csv"), "--camera", str(TEXTBOOK / "camera.json"),
                     "--format", "json", "-o", str(out)]) == 0
    assert Path(res["REPORT"]).read_text(encoding="utf-8") == out.read_text(encoding="utf-8")
    assert res["RESIDUALS"].featureCount() == 4 and res["CENTRE"].featureCount() == 1
    assert json.loads(out.read_text())["n_used"] == res["N_USED"]
