"""A default naming a file of the checkout is rendered relative to it, the same in every clone."""
from omni_common.api import WORKSPACE, format_default


def test_a_file_of_the_checkout_is_shown_relative_to_it():
    assert format_default(f'{WORKSPACE}/worlds/maze.world') == '<workspace>/worlds/maze.world'


def test_other_strings_are_kept():
    assert format_default('/usr/share/maps/a.yaml') == '/usr/share/maps/a.yaml'
    assert format_default(f'{WORKSPACE}x/a.yaml') == f'{WORKSPACE}x/a.yaml'
    assert format_default('') == "''"
