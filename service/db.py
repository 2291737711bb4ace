"""Engine, sessions and schema migrations (Alembic) of the registry."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.engine import make_url
from sqlalchemy.exc import DisconnectionError
from sqlalchemy.orm import Session, sessionmaker

REPO_ROOT = Path(__file__).resolve().parents[1]
MIGRATIONS = REPO_ROOT / "migrations"
"""Beside the package (a checkout or an editable install, as in the Dockerfile)."""
PACKAGED_MIGRATIONS = Path(__file__).resolve().parent / "migrations"
"""The copy an installed wheel carries (setup.py puts it there)."""
UPGRADE_COMMAND = "xrl db upgrade"


def migrations_folder() -> Path:
    """migrations/ beside the package, else the copy inside it (a wheel), else ./migrations."""
    for folder in (MIGRATIONS, PACKAGED_MIGRATIONS, Path.cwd() / "migrations"):
        if (folder / "env.py").exists():
            return folder
    raise FileNotFoundError(f"no Alembic migrations folder at {MIGRATIONS}, "
                            f"{PACKAGED_MIGRATIONS} or ./migrations")


def make_engine(url: str) -> Engine:
    """An engine for `url`; SQLite files get WAL mode, foreign keys and a busy timeout."""
    u = make_url(url)
    kwargs: dict[str, Any] = {}
    if u.get_backend_name() == "sqlite":
        database = u.database or ""
        if database and database != ":memory:" and not database.startswith("file:"):
            Path(database).parent.mkdir(parents=True, exist_ok=True)
        kwargs["connect_args"] = {"timeout": 30, "check_same_thread": False}
    engine = create_engine(url, **kwargs)
    if u.get_backend_name() == "sqlite":
        database = u.database or ""
        if database and database != ":memory:" and not database.startswith("file:"):
            path = os.path.abspath(database)

            @event.listens_for(engine, "checkout")
            def _file_still_there(_conn: Any, _record: Any, _proxy: Any) -> None:
                # An open SQLite connection outlives its file (a lost volume, a moved folder)
                # and would write into nothing: drop it, so the next connect fails loudly.
                if not os.path.exists(path):
                    raise DisconnectionError(f"the SQLite database file {path} is gone")

        @event.listens_for(engine, "connect")
        def _sqlite_pragmas(dbapi_conn: Any, _record: Any) -> None:
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute("PRAGMA foreign_keys=ON")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.close()

    return engine


def session_factory(engine: Engine) -> sessionmaker[Session]:
    return sessionmaker(engine, expire_on_commit=False)


def alembic_config(url: str) -> Any:
    """Alembic's config, found from the package (no alembic.ini or working directory needed)."""
    from alembic.config import Config

    cfg = Config()
    cfg.set_main_option("script_location", str(migrations_folder()))
    cfg.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    return cfg


def head_revision(url: str) -> str | None:
    from alembic.script import ScriptDirectory

    return ScriptDirectory.from_config(alembic_config(url)).get_current_head()


def current_revision(engine: Engine) -> str | None:
    from alembic.runtime.migration import MigrationContext

    with engine.connect() as conn:
        return MigrationContext.configure(conn).get_current_revision()


def upgrade(url: str, revision: str = "head") -> None:
    """Migrate the database at `url` up to `revision` (the newest by default)."""
    from alembic import command

    make_engine(url).dispose()  # creates the SQLite file's folder
    command.upgrade(alembic_config(url), revision)


def downgrade(url: str, revision: str = "base") -> None:
    from alembic import command

    command.downgrade(alembic_config(url), revision)


class DatabaseBehind(RuntimeError):
    def __init__(self, current: str | None, head: str | None):
        super().__init__(
            f"the database is at schema revision {current or 'none (empty database)'} but this "
            f"version of the service needs {head}; run `{UPGRADE_COMMAND}` (or `alembic upgrade "
            "head`) against the same XRL_DATABASE_URL, then start the service again"
        )
        self.current, self.head = current, head


def check_migrated(engine: Engine, head: str | None) -> None:
    """Raise DatabaseBehind unless the database is at the newest schema revision."""
    current = current_revision(engine)
    if current != head:
        raise DatabaseBehind(current, head)


_PASSWORD_IN_URL = re.compile(r"(?P<head>[A-Za-z][A-Za-z0-9+.-]*://[^:/?#@\s]*:)[^@\s]*@")
_PASSWORD_IN_CONNINFO = re.compile(r"(?P<head>\bpassword\s*=\s*)('(?:[^'\\]|\\.)*'|\S+)", re.I)


def mask_passwords(text: str) -> str:
    """`text` with the password of every URL (`postgresql://xrl:***@db/xrl`) and libpq
    `password=...` masked: for logs, error messages and anything else anyone may read."""
    text = _PASSWORD_IN_URL.sub(r"\g<head>***@", text)
    return _PASSWORD_IN_CONNINFO.sub(r"\g<head>***", text)


def masked_url(url: str) -> str:
    """The database URL as it may be shown: its password replaced by ***."""
    try:
        return make_url(url).render_as_string(hide_password=True)
    except Exception:  # noqa: BLE001 - not a URL SQLAlchemy reads: mask it as text
        return mask_passwords(url)


def unreachable(url: str, e: BaseException) -> str:
    """What failed when the database at `url` could not be used, in one line, passwords
    masked, and what to check."""
    reason = mask_passwords(str(getattr(e, "orig", None) or e)).strip().splitlines()
    return (f"cannot reach the database {masked_url(url)} "
            f"({reason[0] if reason else type(e).__name__}); check XRL_DATABASE_URL "
            "(host, port, user, password) and that the database server is running")
