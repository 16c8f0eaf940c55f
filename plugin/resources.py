"""Where the plugin's files are: the icon and the translations (a leaf: imports nothing of the plugin).

The repository root is both the package and the plugin folder, so the files live in its
``resources`` folder; icons are plain file paths (no compiled Qt resource file), which
QGIS 3 and QGIS 4 load alike.
"""

from __future__ import annotations

import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ICON = os.path.join(ROOT, "resources", "icons", "resect.svg")
I18N_DIR = os.path.join(ROOT, "resources", "i18n")
