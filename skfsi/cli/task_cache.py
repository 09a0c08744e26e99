"""``skfsi cache``."""

from __future__ import annotations

from skfsi.cache import ENV, KINDS

__all__ = ["add_parser", "run"]


def add_parser(sub):
    """The subcommand's parser, with its options, on the subparsers ``sub``."""
    cache = sub.add_parser("cache", help="the cache: its folder and its entries by kind, with "
                                         "their sizes; --clear empties it or one kind")
    cache.add_argument("--clear", nargs="?", const="all", default=None, metavar="KIND",
                       choices=("all", *KINDS),
                       help="delete every entry, or those of one kind: " + ", ".join(KINDS))
    cache.set_defaults(run=run)
    return cache


def run(args) -> None:
    """The cache's folder and entries by kind; with ``--clear``, emptied."""
    from skfsi.cache import cache_dir, clear_cache, entries

    found = entries()
    total = sum(p.stat().st_size for ps in found.values() for p in ps) / 1e6
    print(f"cache: {cache_dir()} ({total:.1f} MB; ${ENV} overrides it)")
    for kind, paths in found.items():
        if paths or kind != "other":
            size = sum(p.stat().st_size for p in paths) / 1e6
            print(f"  {kind:13s} {len(paths):6d} entries {size:9.2f} MB"
                  + (f"  {KINDS[kind]}" if kind in KINDS else ""))
    if args.clear:
        n = clear_cache(None if args.clear == "all" else args.clear)
        print(f"removed {n} files" + ("" if args.clear == "all" else f" ({args.clear})"))
