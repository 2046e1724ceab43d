# The C client: `make` builds envquery (needs libcurl: apt-get install -y libcurl4-openssl-dev).
CC ?= cc
CFLAGS ?= -std=c99 -Wall -Wextra -Werror -O2 -D_DEFAULT_SOURCE
OUT ?= .

$(OUT)/envquery: envquery.c envclient.c envclient.h
	$(CC) $(CFLAGS) -o $@ envquery.c envclient.c -lcurl -lm

clean:
	rm -f envquery
