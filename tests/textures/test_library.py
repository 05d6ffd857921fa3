"""The materials/ library: importable as fray.materials.<family>, documented, every
material traces, unknown names suggest the nearest, and the swatch sheet is labelled."""

import pytest

from fray.engine.texturing import prepare
from fray.materials import FAMILIES, library, lookup


def test_families_and_counts():
    lib = library()
    assert tuple(lib) == FAMILIES
    assert len(lib["woods"]) >= 8 and "T_Wood7" in lib["woods"]
    from fray.materials.woods import T_Wood7

    assert T_Wood7 is lib["woods"]["T_Wood7"] and T_Wood7.name == "T_Wood7"


def test_every_material_is_documented_and_traces():
    import numpy as np

    for fam, mats in library().items():
        for name, m in mats.items():
            assert m.__doc__ and m.__doc__ != type(m).__doc__, f"{fam}.{name} has no docstring"
            assert prepare([(m, np.eye(4), name)]) is not None or not m.textured


def test_unknown_name_suggests_the_nearest():
    import fray.materials.woods as woods

    with pytest.raises(AttributeError, match="did you mean T_Wood7"):
        woods.T_Wod7  # noqa: B018
    with pytest.raises(KeyError, match="did you mean Gold"):
        lookup("Gld")
    assert lookup("metals.Gold").name == "Gold"


def test_swatch_sheet_is_labelled(tmp_path):
    import numpy as np
    from PIL import Image as PILImage

    from fray.engine.image import Image
    from fray.materials.metals import Gold
    from fray.materials.swatches import LABEL_PX, label_png, sheet
    from fray.materials.woods import T_Wood7

    img, names = sheet({"woods.T_Wood7": T_Wood7, "metals.Gold": Gold}, cell=24, spp=1,
                       columns=2)
    assert img.beauty.shape == (24 + LABEL_PX, 48, 3)
    out = tmp_path / "sheet.exr"
    img.save(out)
    label_png(out.with_suffix(".png"), names, 24, 2)
    assert Image.load(out).metadata["swatches"] == "woods.T_Wood7; metals.Gold"
    strip = PILImage.open(out.with_suffix(".png")).convert("L").crop((0, 25, 48, 24 + LABEL_PX))
    assert np.asarray(strip).max() > 150  # the labels are drawn
