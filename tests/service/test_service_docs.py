from service.app import STATIC


def test_swagger_ui_is_served_from_the_package(client):
    html = client.get("/docs").text
    assert "/static/swagger-ui/swagger-ui-bundle.js" in html
    assert "/static/swagger-ui/swagger-ui.css" in html
    assert "cdn" not in html.lower() and "https://" not in html
    js = client.get("/static/swagger-ui/swagger-ui-bundle.js")
    assert js.status_code == 200 and len(js.content) > 500_000
    assert js.content == (STATIC / "swagger-ui" / "swagger-ui-bundle.js").read_bytes()
    assert client.get("/static/swagger-ui/swagger-ui.css").status_code == 200
    assert client.get("/openapi.json").json()["info"]["title"] == "xrl-explain"
    assert client.get("/redoc").status_code == 404  # ReDoc would need a CDN


def test_the_settings_table_lists_every_setting():
    import re
    from pathlib import Path

    from service.settings import Settings

    text = (Path(__file__).resolve().parents[2] / "docs" / "service.md").read_text()
    table = text.split("## Settings (environment, prefix `XRL_`)")[1].split("\n\n")[1]
    documented = set(re.findall(r"^\| `XRL_([A-Z_]+)` \|", table, re.M))
    assert documented == {name.upper() for name in Settings.model_fields}
