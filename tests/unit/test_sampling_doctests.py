import doctest

import pytest

from granular_slip.sampling import profiles, slabs, wall


@pytest.mark.parametrize("module", [slabs, profiles, wall])
def test_docstring_examples_run(module):
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
