"""agents.markdown.pipe_table: the one markdown table writer."""

from agents.markdown import pipe_table


def test_a_pipe_table_is_header_rule_and_rows_with_cells_as_str_gives_them():
    table = pipe_table(("policy", "episodes"), [["planner", 60], ("models/td3", "–")])
    assert table.splitlines() == [
        "| policy | episodes |",
        "|---|---|",
        "| planner | 60 |",
        "| models/td3 | – |",
    ]
    assert pipe_table(["a"], []) == "| a |\n|---|"
