"""Sections derived in worker processes give what the serial path gives."""

from derive import emit, parallel, render


def test_worker_products_equal_serial_rendering():
    names = ("derive.model", "derive.stability")
    forked = parallel.all_products(workers=2, progress=False, names=names)
    assert list(forked) == list(names)
    for name in names:
        p = forked[name]
        assert p.markdown == render.section_markdown(name)
        assert p.source == emit.render_one(p.generated_name)
        assert p.rederived == __import__(name, fromlist=["x"]).rederived()


def test_assembled_document_is_the_serial_document():
    sections = ["## A\n\nx\n", "## B\n\ny"]
    text = render.assemble(sections)
    assert text.startswith(render.derivations_header())
    assert text.endswith("## B\n\ny\n")
    assert "\n## A\n\nx\n\n## B" in text


def test_assembled_files_list_every_module_in_init():
    files = emit.assemble_files([("model", "a\n"), ("stability", "b\n")])
    assert files["model.py"] == "a\n" and files["stability.py"] == "b\n"
    assert "__all__ = ['declaration', 'model', 'stability']" in files["__init__.py"]
    assert files["declaration.py"] == emit.render_declaration()    # the declaration's tables, always emitted
