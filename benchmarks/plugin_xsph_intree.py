"""The stabiliser ``xsph_intree`` for ``bench_plugin_stabiliser.py``: the plugin's XSPH
stabiliser with its loops taken from the in-tree copy of the template
(``xsph_loops_intree.py``, loaded the same way by ``load_loops``), registered through the
same ``mpsframe_register`` hook under another name. Everything but the loop module is
shared with the plugin, so the benchmark compares the loops alone."""

from pathlib import Path

from mpsframe.hookspecs import hookimpl
from mpsframe_xsph.xsph import XSPH


class XSPHInTree(XSPH):
    """The XSPH correction of mpsframe-xsph with the in-tree copy of its loop template."""

    name = "xsph_intree"
    loops_template = Path(__file__).with_name("xsph_loops_intree.py")
    example_config = {"stabilisers": [{"name": "xsph_intree", "epsilon": 0.3}]}


@hookimpl
def mpsframe_register(registry):
    registry.add("stabiliser", XSPHInTree)
