"""``qcar derive [--check]``: regenerate generated/ from derive/, or check it is fresh; ``qcar derive --model
FILE --out DIR``: the generated modules of a declared model, for inspection."""

from derive import cli as derive_cli


def register(sub):
    p = sub.add_parser("derive", help="regenerate generated/ from the SymPy derivations (or --check)",
                       description="Run the derivations in derive/ and write the numeric modules in "
                                   "generated/. With --check, regenerate into a temporary directory "
                                   "and exit 1 with a unified diff if anything differs. With --model FILE "
                                   "--out DIR, derive a declared model (qcar.models) and write its modules "
                                   "(declaration.py, model.py) and its page (model.md) into DIR.")
    derive_cli.add_arguments(p)
    p.add_argument("--model", metavar="FILE", default=None,
                   help="a model file (TOML: qcar.models) to derive instead of the paper's model; needs --out")
    p.add_argument("--force", action="store_true",
                   help="with --model: write into an --out directory that holds files qcar did not write")
    p.set_defaults(func=run, _inputs=("model",), _outputs=("out",))


def run(args):
    if args.model is None:
        if args.force:
            from qcar.errors import InputError

            raise InputError("--force goes with --model FILE --out DIR")
        return derive_cli.run(args)
    from derive import declaration
    from qcar.commands._common import note, say
    from qcar.errors import InputError
    from qcar.io import checked_dir, write_text, writable_dir
    from qcar.models import derive_files, read_model_file

    if args.check:
        raise InputError("--check is the drift check of generated/; a declared model has no committed modules "
                         "to check: give --model FILE --out DIR")
    if args.out is None:
        raise InputError("--model FILE needs --out DIR: a declared model's modules are written there for "
                         "inspection (qcar itself derives and caches them on first use)")
    name, terms, _, ordering = read_model_file(args.model)
    try:                                # the declaration and --out refused before the SymPy work, not after it
        decl = declaration.user_declaration(name, terms)
        declaration.ordering_with(decl, ordering)
    except declaration.DeclarationError as exc:
        raise InputError(f"--model {str(args.model)!r}: {exc}") from None
    checked_dir(args.out, "--out", owned=True, force=args.force)
    note(f"[derive] deriving the declared model {name!r} ...")
    files = derive_files(name, terms, ordering=ordering)
    out = writable_dir(args.out, "--out", owned=True, force=args.force)
    for fname, text in {**files, declaration.MODEL_DOC: declaration.markdown(decl)}.items():
        say(f"wrote {write_text(out / fname, text)}")
    return 0
