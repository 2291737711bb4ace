from service.main import STATIC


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
