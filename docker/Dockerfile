# The workspace on a clean Debian 12, set up by the same script the README uses.
#   docker build -f docker/Dockerfile -t iiwa-teleop .
#   docker run --rm iiwa-teleop                 # headless demo with the simulated operator
#   docker run --rm iiwa-teleop make test       # the full test suite
FROM debian:bookworm

ENV DEBIAN_FRONTEND=noninteractive LANG=C.UTF-8
# make and git are what the README's two commands assume on the host; the script does the rest.
RUN apt-get update && apt-get install -y --no-install-recommends make git ca-certificates \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /ws
COPY . /ws
RUN scripts/setup.sh && rm -rf /var/lib/apt/lists/*

CMD ["make", "demo"]
