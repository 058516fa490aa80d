# layerjam in a container: the same set-up as the README (scripts/setup.sh installs the Debian
# packages and the venv), then the verification job writes its report to /report.
#   docker build -f docker/Dockerfile -t layerjam .
#   docker run --rm -v "$PWD/report:/report" layerjam                 # quick suite
#   docker run --rm -v "$PWD/report:/report" layerjam --suite paper   # full reproduction
#   docker run --rm --entrypoint ./run.sh layerjam test               # the tests
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive LANG=C.UTF-8
RUN apt-get update -q && apt-get install -y -q --no-install-recommends git ca-certificates \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /layerjam
COPY . /layerjam
RUN ./run.sh setup && rm -rf /var/lib/apt/lists/*
VOLUME ["/report"]
ENTRYPOINT ["./run.sh", "verify", "--out", "/report", "--cache", "/report/.cache"]
