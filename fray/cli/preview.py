"""`fray preview`: serve a page that re-renders the scene progressively on every save."""

from __future__ import annotations

import sys

from .common import CliError, positive, seed


def _preview_parser(sub, debug):
    from ..preview.tev import DEFAULT
    from .render import _integrators

    p = sub.add_parser("preview", parents=[debug],
                       help="live preview in the browser: re-render on every save")
    p.add_argument("scene", nargs="?", default="showcase",
                   help="path to a .py scene module, or a bundled scene's name")
    p.add_argument("--port", type=int, default=8000, help="TCP port (default 8000; 0: any)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to bind (default 127.0.0.1); any other than a loopback "
                        "address prints an access token the page must carry")
    p.add_argument("-W", "--width", type=positive(int), default=640)
    p.add_argument("-H", "--height", type=positive(int), default=480)
    p.add_argument("--spp", type=positive(int), default=4,
                   help="samples per pixel of the final pass (default 4)")
    p.add_argument("--seed", type=seed, default=0)
    p.add_argument("--integrator", choices=_integrators(), default=None,
                   help="how radiance is computed (default: the scene's, else whitted)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="a parameter of the scene's scene() (repeatable)")
    p.add_argument("--tev", nargs="?", const=DEFAULT, default=None, metavar="HOST:PORT",
                   help=f"also stream the passes to the tev viewer (default {DEFAULT})")


def _preview(args):
    import asyncio

    from ..engine.renderer import _check_size
    from ..preview.server import Preview, access_token, serve
    from ..preview.source import SceneSource
    from ..scene.loader import SceneError, parse_sets

    if not 0 <= args.port < 65536:
        raise CliError(f"preview: port {args.port} out of range")
    try:
        _check_size(args.width, args.height, args.spp)
        sets = parse_sets(args.sets)
        source = SceneSource(args.scene)
    except (ValueError, SceneError) as e:
        raise CliError(f"preview: {e}") from e
    tev = _tev(args.tev) if args.tev is not None else None
    token = access_token(args.host)
    preview = Preview(source, args.width, args.height, args.spp, sets, seed=args.seed,
                      integrator=args.integrator, tev=tev)

    def ready(url):
        print(f"fray preview: {source.path} at {url}", file=sys.stderr)
        if token:
            print(f"fray preview: access token {token} (the URL above carries it)",
                  file=sys.stderr)
        print("fray preview: Ctrl-C to stop", file=sys.stderr)

    try:
        asyncio.run(serve(preview, args.host, args.port, token, ready=ready))
    except OSError as e:  # the port is taken, the address is not this machine's
        raise CliError(f"preview: cannot serve on {args.host}:{args.port}: "
                       f"{e.strerror or e}") from e
    except KeyboardInterrupt:
        print("fray preview: stopped", file=sys.stderr)
    finally:
        if tev is not None:
            tev.close()
    return 0


def _tev(address):
    from ..preview.tev import Tev, parse_address

    try:
        host, port = parse_address(address)
        return Tev(host, port)
    except ValueError as e:
        raise CliError(f"preview: --tev: {e}") from e
    except OSError as e:
        raise CliError(f"preview: --tev: cannot reach tev at {address}: "
                       f"{e.strerror or e} (is tev running?)") from e
