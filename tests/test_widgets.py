"""Explorable figures: the static explorer pre-renders one frame per value and links it in the browser."""

import ipywidgets as widgets
import matplotlib.pyplot as plt

from rlbook_lib.widgets import frames_product, static_explorer


def draw(gamma, noise=0.0):
    fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0, 1], [0, gamma + noise])
    return fig


def test_one_parameter_gives_a_jslinked_stack_of_frames():
    box = static_explorer(draw, gamma=[0.5, 0.9, 0.99])
    slider, stack = box.children
    assert isinstance(slider, widgets.SelectionSlider) and isinstance(stack, widgets.Stack)
    assert len(stack.children) == 3 and all(isinstance(c, widgets.Image) for c in stack.children)
    assert len({c.value for c in stack.children}) == 3  # the frames differ
    assert stack.children[0].value[:8] == b"\x89PNG\r\n\x1a\n"
    assert slider.index == stack.selected_index == 1
    assert any(link.source == (slider, "index") and link.target == (stack, "selected_index") for link in box.links)


def test_two_parameters_give_nested_stacks():
    box = static_explorer(draw, gamma=[0.5, 0.9], noise=[0.0, 0.1, 0.2])
    g, n, outer = box.children
    assert len(outer.children) == 2 and all(len(inner.children) == 3 for inner in outer.children)
    for inner in outer.children:
        assert any(link.source == (n, "index") and link.target == (inner, "selected_index") for link in box.links)
    assert len(frames_product(gamma=[0.5, 0.9], noise=[0.0, 0.1, 0.2])) == 6
